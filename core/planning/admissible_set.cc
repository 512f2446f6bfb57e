#include "core/planning/admissible_set.h"

#include <algorithm>
#include <queue>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/budget/budgeted_sort.h"
#include "core/complexity/incremental_bdm.h"
#include "core/planning/completion_bound.h"

namespace kplan {

absl::Status AdmissibleSet::Finish(WorkBudget* budget) {
  if (absl::Status s = SortWithBudget(codes_, budget); !s.ok()) return s;
  codes_.erase(std::unique(codes_.begin(), codes_.end()), codes_.end());
  if (absl::Status s = ChargeBudget(budget, static_cast<int64_t>(codes_.size()),
                                    "admissible set lcp");
      !s.ok()) {
    return s;
  }
  BudgetTicker ticker(budget);
  lcp_.assign(codes_.size(), 0);
  for (size_t i = 1; i < codes_.size(); ++i) {
    int d = 0;
    while (d < length_ && CodeSymbol(codes_[i], length_, d) ==
                              CodeSymbol(codes_[i - 1], length_, d)) {
      ++d;
    }
    lcp_[i] = static_cast<uint8_t>(d);
    if (!ticker.Tick()) return ticker.status();
  }
  total_ = 1;
  for (int i = 0; i < length_; ++i) total_ *= num_actions_;
  trie_.clear();
  if (codes_.empty()) return absl::OkStatus();
  const int m = num_actions_;
  // The trie grows a node (m slots) at a time; charge ahead in steps.
  constexpr size_t kChargeNodes = size_t{1} << 14;
  const int64_t step_bytes = static_cast<int64_t>(kChargeNodes * m * 4);
  size_t charged_nodes = 0;
  trie_.assign(m, 0);
  uint32_t path[StageClasses::kMaxLength + 1];  // node at each depth
  path[0] = 0;
  for (size_t i = 0; i < codes_.size(); ++i) {
    for (int d = lcp_[i]; d < length_; ++d) {
      const int a = CodeSymbol(codes_[i], length_, d);
      const size_t slot = size_t{path[d]} * m + a;
      if (d == length_ - 1) {
        trie_[slot] = kLeaf;
      } else {
        const uint32_t node = static_cast<uint32_t>(trie_.size() / m);
        if (node >= charged_nodes) {
          if (absl::Status s = ChargeBudget(budget, step_bytes,
                                            "admissible "
                                            "set trie");
              !s.ok()) {
            return s;
          }
          charged_nodes += kChargeNodes;
        }
        trie_[slot] = node;
        trie_.resize(trie_.size() + m, 0);
        path[d + 1] = node;
      }
    }
    if (!ticker.Tick()) return ticker.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<AdmissibleSet> AdmissibleSet::FromClasses(
    const StageClasses& classes, double limit, int64_t max_sequences,
    WorkBudget* budget) {
  AdmissibleSet set;
  set.length_ = classes.length();
  set.num_actions_ = classes.num_actions();
  const uint64_t count = classes.SequencesAtMost(limit);
  if (count == classes.total_sequences()) {
    set.all_ = true;
    set.total_ = count;
    return set;
  }
  if (count > static_cast<uint64_t>(max_sequences)) {
    return absl::ResourceExhaustedError(absl::StrFormat(
        "limit %g admits %d sequences of length %d, more than max_sequences "
        "= %d",
        limit, count, set.length_, max_sequences));
  }
  // The codes, and the sort's buffer of the same size.
  if (absl::Status s = ChargeBudget(
          budget, static_cast<int64_t>(count * sizeof(SequenceCode)),
          "admissible set codes");
      !s.ok()) {
    return s;
  }
  set.codes_.reserve(count);
  const size_t n = classes.ClassesAtMost(limit);
  for (size_t i = 0; i < n; ++i) {
    classes.ForEachLabeling(
        i, [&](SequenceCode code) { set.codes_.push_back(code); });
    // A class has at most m! / (m - d)! labelings (15! for 15 actions would
    // be too many, but then count would exceed max_sequences).
    if (absl::Status s = CheckBudget(budget); !s.ok()) return s;
  }
  if (absl::Status s = set.Finish(budget); !s.ok()) return s;
  return set;
}

AdmissibleSet AdmissibleSet::FromCodes(int num_actions, int length,
                                       std::vector<SequenceCode> codes) {
  AdmissibleSet set;
  set.length_ = length;
  set.num_actions_ = num_actions;
  set.codes_ = std::move(codes);
  // No budget: always completes.
  set.Finish(nullptr).IgnoreError();
  if (set.codes_.size() == set.total_) {
    set.all_ = true;
    set.codes_.clear();
    set.lcp_.clear();
    set.trie_.clear();
  }
  return set;
}

absl::StatusOr<AdmissibleSet> AdmissibleSet::Search(
    std::shared_ptr<const CtmTable> table, BdmConfig config, int num_actions,
    int length, double limit, AdmissibleSearch order, double margin,
    int64_t max_nodes, WorkBudget* budget) {
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (length < 1 || length > StageClasses::kMaxLength) {
    return absl::InvalidArgumentError(
        absl::StrFormat("stage length must be in 1..%d, got %d",
                        StageClasses::kMaxLength, length));
  }
  if (num_actions < 1 || num_actions > table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_actions must be in 1..%d (the table alphabet), got %d",
        table->alphabet(), num_actions));
  }
  if (!(margin >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("margin must be >= 0, got %g", margin));
  }
  absl::StatusOr<IncrementalBdm> bdm = IncrementalBdm::Create(table, config);
  if (!bdm.ok()) return bdm.status();
  absl::StatusOr<CompletionBound> bound =
      CompletionBound::Create(table, config, static_cast<uint32_t>(length));
  if (!bound.ok()) return bound.status();

  struct Entry {
    double cost;
    SequenceCode code;
    BdmPrefix prefix;
  };
  // Min-heap on (cost, code): deterministic.
  auto greater = [](const Entry& a, const Entry& b) {
    if (a.cost != b.cost) return a.cost > b.cost;
    return a.code > b.code;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(greater)> open(
      greater);
  AdmissibleSet set;
  set.length_ = length;
  set.num_actions_ = num_actions;
  set.certified_ = order == AdmissibleSearch::kBound;
  const double stop =
      order == AdmissibleSearch::kBound ? limit : limit + margin;
  open.push(Entry{0.0, 0, bdm->Empty()});
  // Charged ahead in steps as the open list (a vector that doubles), the
  // codes and the BDM chain grow.
  constexpr int64_t kStep = int64_t{1} << 22;
  int64_t charged = 0;
  auto in_use = [&] {
    return static_cast<int64_t>(2 * open.size() * sizeof(Entry) +
                                2 * set.codes_.size() * sizeof(SequenceCode) +
                                bdm->chain_bytes());
  };
  BudgetTicker ticker(budget, 1024);
  while (!open.empty()) {
    const Entry e = open.top();
    if (e.cost > stop) break;
    open.pop();
    if (max_nodes > 0 && set.nodes_expanded_ >= max_nodes) {
      return absl::ResourceExhaustedError(absl::StrFormat(
          "admissible-set search exceeded max_nodes = %d", max_nodes));
    }
    if (!ticker.Tick()) return ticker.status();
    if (const int64_t need = in_use(); need > charged) {
      if (absl::Status s = ChargeBudget(budget, need - charged + kStep,
                                        "admissible-set search");
          !s.ok()) {
        return s;
      }
      charged = need + kStep;
    }
    ++set.nodes_expanded_;
    if (static_cast<int>(e.prefix.length) == length) {
      if (bdm->Cost(e.prefix) <= limit) set.codes_.push_back(e.code);
      continue;
    }
    const bool terminal = static_cast<int>(e.prefix.length) + 1 == length;
    for (int a = 0; a < num_actions; ++a) {
      Entry child{0, (e.code << 4) | static_cast<SequenceCode>(a),
                  bdm->Extend(e.prefix, static_cast<Symbol>(a))};
      if (order == AdmissibleSearch::kMargin || terminal) {
        child.cost = bdm->Cost(child.prefix);
      } else {
        child.cost = std::max(e.cost, bound->Bound(*bdm, child.prefix));
      }
      open.push(child);
    }
  }
  {
    // The open list is no longer needed: free it before the trie is built.
    decltype(open) empty(greater);
    std::swap(open, empty);
  }
  if (absl::Status s = set.Finish(budget); !s.ok()) return s;
  if (set.codes_.size() == set.total_) {
    set.all_ = true;
    set.codes_.clear();
    set.lcp_.clear();
    set.trie_.clear();
  }
  return set;
}

}  // namespace kplan
