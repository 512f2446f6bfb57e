// TreeEnumerator: exhaustive enumeration of an (n, m) machine space by
// defining transition entries only when a run first reads them.
//
// A run depends only on the entries it reads, so the enumerator simulates a
// partial machine until it reads an undefined entry and then branches over
// that entry's choices. Every result is completed analytically and exactly:
//  * unread entries: a leaf with k entries defined stands for
//    (2nm + m)^(nm - k) machines;
//  * halting happens exactly at a branch (a defined entry never halts, or the
//    run would have ended there), and a machine whose entries are all
//    defined without halting never halts;
//  * mirror (optional): only machines whose first move is R are run; each
//    output is also recorded reversed for the L-first mirror images;
//  * relabeling (optional): a new symbol is always the lowest unused one and
//    a new state the lowest unreferenced one, weighted by how many unused
//    symbols / states it stands for (outputs keep their orbit under
//    relabelings that fix the blank, so class and orbit counts stay exact);
//  * non-halting filters (optional): a run on fresh blank tape whose blank
//    entries keep moving outward through a cycle of states (an escapee), or
//    a stretch between branchings that cycles or cycles translated (see
//    cycle_detector.h), is cut as non-halting.
// Counts equal plain enumeration of all (2nm + m)^(nm) machines; the tests
// check this on (2,2), (3,2) and (2,3).
//
// For threads, ExploreRoot() can stop at a fixed branching depth and return
// the subtrees there as tasks; ExploreTask() runs one on any thread. The
// root's leaves plus all tasks cover the space exactly once.
//
// Not thread-safe: one TreeEnumerator per thread.
#ifndef KPLAN_CORE_CTM_TREE_ENUMERATOR_H_
#define KPLAN_CORE_CTM_TREE_ENUMERATOR_H_

#include <cstdint>
#include <vector>

#include "core/ctm/cycle_detector.h"
#include "core/ctm/machine.h"
#include "core/ctm/output_counts.h"

namespace kplan::ctm {

class TreeEnumerator {
 public:
  struct Options {
    uint64_t step_limit = 0;  // REQUIRES: >= 1
    bool mirror = true;
    bool relabel = true;
    bool filter_escapees = true;
  };

  // One branch decision: the choice made for the entry read at that depth.
  struct Choice {
    Symbol write = 0;
    int8_t move = 0;
    uint8_t next = 0;
    bool operator==(const Choice&) const = default;
  };

  // The subtree below a sequence of (non-halting) choices.
  struct Task {
    std::vector<Choice> path;
    uint64_t machines = 0;  // machines of the space it stands for
  };

  // REQUIRES: space.FitsInUint64().
  TreeEnumerator(const MachineSpace& space, const Options& options);

  // Enumerates the space into `counts`. With tasks != nullptr, subtrees at
  // branching depth `frontier_depth` are appended to *tasks instead of being
  // explored (and their machines are not added to counts).
  void ExploreRoot(OutputCounts& counts, int frontier_depth,
                   std::vector<Task>* tasks);
  // Enumerates one task's subtree into `counts`.
  void ExploreTask(const Task& task, OutputCounts& counts);

  // Transitions simulated so far.
  uint64_t steps() const { return total_steps_; }

 private:
  void Reset();
  void Simulate();
  void Branch(int entry);
  void TryChoice(int entry, const Choice& choice, uint64_t multiplicity);
  bool Escapes(int dir) const;

  MachineSpace space_;
  Options options_;
  std::vector<uint64_t> completion_;  // completion_[k] = choices^(nm - k)

  // Current run.
  TransitionTable table_;  // move == 0 marks an undefined entry
  std::vector<Symbol> tape_;
  int64_t center_ = 0;
  int64_t pos_ = 0, lo_ = 0, hi_ = 0;
  uint32_t row_ = 0;
  uint64_t steps_ = 0;
  int defined_ = 0;
  int symbols_used_ = 1;  // symbols 0..symbols_used_-1 may be on the tape
  int states_used_ = 1;   // states 0..states_used_-1 are referenced
  uint64_t weight_ = 1;   // machines per leaf from relabeling
  bool mirrored_ = false;
  std::vector<Choice> path_;
  std::vector<Symbol> saved_tapes_;  // one tape copy per branching depth
  CycleDetector cycles_;  // for the current stretch only: no saving needed

  // Where results go.
  OutputCounts* counts_ = nullptr;
  int frontier_depth_ = -1;
  std::vector<Task>* tasks_ = nullptr;
  const std::vector<Choice>* forced_ = nullptr;
  uint64_t total_steps_ = 0;
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_TREE_ENUMERATOR_H_
