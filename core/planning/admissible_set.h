// AdmissibleSet: SCAP's A_k = {a in A^l : K(a) <= L_k} for one stage length.
//
// Built either (a) from StageClasses (every labeling of the classes under the
// limit: exact, fast, preferred) or (b) by the appendix's uniform-cost search
// over prefixes with cost = BDM of the prefix, stopping once the cheapest
// open prefix costs more than L + margin (no guarantee of completeness unless
// the prefix costs are monotone; `certified()` is false), or (c) the same
// search ordered by the admissible completion bound, which stops as soon as
// the bound exceeds L and is therefore certified complete.
//
// When the limit admits every sequence of A^l the set is `all()` and stores
// no codes (SCAP then runs plain DP inside the stage). Otherwise codes are
// kept sorted (lexicographic) with the longest common prefix of each code
// with its predecessor, and as a trie (m child slots of 4 bytes per inner
// node) for SCAP's branch-and-bound scan.
//
// Immutable after creation; safe to share across threads.
#ifndef KPLAN_CORE_PLANNING_ADMISSIBLE_SET_H_
#define KPLAN_CORE_PLANNING_ADMISSIBLE_SET_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/budget/work_budget.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"
#include "core/planning/stage_classes.h"

namespace kplan {

enum class AdmissibleSearch {
  kMargin,  // the appendix: cost = prefix BDM, stop above limit + margin
  kBound,   // cost = admissible bound, stop above limit (certified)
};

class AdmissibleSet {
 public:
  static constexpr int64_t kDefaultMaxSequences = int64_t{1} << 25;

  // RESOURCE_EXHAUSTED if more than max_sequences sequences (and not all of
  // A^l) are admitted (known before any work). `budget` (may be null) is
  // polled and charged the set's memory; its stop status is returned.
  static absl::StatusOr<AdmissibleSet> FromClasses(
      const StageClasses& classes, double limit,
      int64_t max_sequences = kDefaultMaxSequences,
      WorkBudget* budget = nullptr);

  // Uniform-cost search over A^length. INVALID_ARGUMENT for a bad config,
  // length, action count or negative margin; RESOURCE_EXHAUSTED after
  // max_nodes expansions (0 = no limit). `budget` as for FromClasses (its
  // open list and codes are charged as they grow).
  static absl::StatusOr<AdmissibleSet> Search(
      std::shared_ptr<const CtmTable> table, BdmConfig config, int num_actions,
      int length, double limit, AdmissibleSearch order, double margin = 0,
      int64_t max_nodes = 0, WorkBudget* budget = nullptr);

  // Explicit codes (deduplicated and sorted here). REQUIRES: each code has
  // `length` symbols < num_actions.
  static AdmissibleSet FromCodes(int num_actions, int length,
                                 std::vector<SequenceCode> codes);

  int length() const { return length_; }
  int num_actions() const { return num_actions_; }
  bool all() const { return all_; }
  bool certified() const { return certified_; }
  // Number of sequences (m^l when all()).
  uint64_t size() const { return all_ ? total_ : codes_.size(); }
  bool empty() const { return size() == 0; }
  // Sorted codes and longest common prefixes (lcp[0] = 0). Empty when all().
  const std::vector<SequenceCode>& codes() const { return codes_; }
  const std::vector<uint8_t>& lcp() const { return lcp_; }
  // Trie of the codes: node 0 is the root (depth 0); the child of inner node
  // u by action a is trie()[u * num_actions() + a]: 0 if absent, kLeaf at
  // depth length() - 1, else the child's node id. Empty when all() or empty.
  static constexpr uint32_t kLeaf = 0xFFFFFFFFu;
  const std::vector<uint32_t>& trie() const { return trie_; }
  size_t bytes() const {
    return codes_.capacity() * sizeof(SequenceCode) + lcp_.capacity() +
           trie_.capacity() * sizeof(uint32_t);
  }
  // Nodes expanded by Search() (0 otherwise).
  int64_t nodes_expanded() const { return nodes_expanded_; }

 private:
  AdmissibleSet() = default;
  // Sorts, dedupes, builds lcp and trie; polls and charges `budget`.
  absl::Status Finish(WorkBudget* budget);

  int length_ = 0;
  int num_actions_ = 0;
  bool all_ = false;
  bool certified_ = true;
  uint64_t total_ = 0;
  int64_t nodes_expanded_ = 0;
  std::vector<SequenceCode> codes_;
  std::vector<uint8_t> lcp_;
  std::vector<uint32_t> trie_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_PLANNING_ADMISSIBLE_SET_H_
