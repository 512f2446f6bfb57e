#include "core/ctm/tree_enumerator.h"

#include <algorithm>
#include <cstring>

namespace kplan::ctm {

TreeEnumerator::TreeEnumerator(const MachineSpace& space,
                               const Options& options)
    : space_(space), options_(options) {
  const int entries = space_.entries();
  completion_.resize(entries + 1);
  for (int k = 0; k <= entries; ++k) completion_[k] = space_.Power(entries - k);
  tape_.assign(2 * options_.step_limit + 3, 0);
  center_ = static_cast<int64_t>(options_.step_limit) + 1;
  saved_tapes_.assign(static_cast<size_t>(entries) * tape_.size(), 0);
  path_.reserve(entries);
}

void TreeEnumerator::Reset() {
  table_.fill(Transition{});
  std::fill(tape_.begin(), tape_.end(), 0);
  pos_ = lo_ = hi_ = center_;
  row_ = 0;
  steps_ = 0;
  defined_ = 0;
  symbols_used_ = 1;
  states_used_ = 1;
  weight_ = 1;
  mirrored_ = false;
  path_.clear();
}

void TreeEnumerator::ExploreRoot(OutputCounts& counts, int frontier_depth,
                                 std::vector<Task>* tasks) {
  Reset();
  counts_ = &counts;
  tasks_ = tasks;
  frontier_depth_ = tasks == nullptr ? -1 : frontier_depth;
  static const std::vector<Choice> kNone;
  forced_ = &kNone;
  uint64_t delegated = 0;
  const size_t first_task = tasks == nullptr ? 0 : tasks->size();
  Simulate();
  if (tasks != nullptr) {
    for (size_t i = first_task; i < tasks->size(); ++i) {
      delegated += (*tasks)[i].machines;
    }
  }
  counts.AddMachines(completion_[0] - delegated);
  tasks_ = nullptr;
  counts_ = nullptr;
}

void TreeEnumerator::ExploreTask(const Task& task, OutputCounts& counts) {
  Reset();
  counts_ = &counts;
  tasks_ = nullptr;
  frontier_depth_ = -1;
  forced_ = &task.path;
  Simulate();
  counts.AddMachines(task.machines);
  counts_ = nullptr;
}

bool TreeEnumerator::Escapes(int dir) const {
  const int m = space_.symbols();
  bool seen[kMaxStates] = {};
  uint32_t row = row_;
  while (true) {
    const int q = static_cast<int>(row) / m;
    if (seen[q]) return true;
    seen[q] = true;
    const Transition& t = table_[row];
    if (t.move != dir) return false;  // undefined (0), halting or turning
    row = t.next_row;
  }
}

void TreeEnumerator::Simulate() {
  const uint64_t limit = options_.step_limit;
  Symbol* tape = tape_.data();
  const Transition* table = table_.data();
  int64_t pos = pos_, lo = lo_, hi = hi_;
  uint32_t row = row_;
  uint64_t steps = steps_;
  bool branch = false;
  const bool filters = options_.filter_escapees;
  cycles_.Begin(steps, pos);
  while (steps < limit) {
    const Transition t = table[row + tape[pos]];
    if (t.move == 0) {
      branch = true;
      break;
    }
    tape[pos] = t.write;
    ++steps;
    pos += t.move;
    row = t.next_row;
    int edge = 0;
    if (pos > hi) {
      hi = pos;
      edge = 1;
    } else if (pos < lo) {
      lo = pos;
      edge = -1;
    }
    if (filters) {
      if (edge != 0) {
        row_ = row;
        if (Escapes(edge)) break;
      }
      if (cycles_.Check(tape, pos, row, lo, hi, steps, edge)) break;
    }
  }
  total_steps_ += steps - steps_;
  pos_ = pos;
  lo_ = lo;
  hi_ = hi;
  row_ = row;
  steps_ = steps;
  if (branch) Branch(static_cast<int>(row + tape[pos]));
  // Otherwise: step limit reached or escapee, a non-halting leaf.
}

void TreeEnumerator::Branch(int entry) {
  const int depth = defined_;
  const int m = space_.symbols();
  const int n = space_.states();
  if (depth == frontier_depth_) {
    tasks_->push_back(
        Task{path_, (mirrored_ ? 2 : 1) * weight_ * completion_[depth]});
    return;
  }
  const bool forced = depth < static_cast<int>(forced_->size());
  // Writes: each symbol in use, plus (with relabeling) the lowest unused one
  // standing for all m - symbols_used_ unused ones.
  const int plain_writes = options_.relabel ? symbols_used_ : m;
  const bool new_symbol = options_.relabel && symbols_used_ < m;
  if (!forced) {
    // Halting choices end the run here, after `depth + 1` entries defined.
    Symbol* cell = &tape_[pos_];
    const Symbol old = *cell;
    const Symbol* out = &tape_[lo_];
    const int length = static_cast<int>(hi_ - lo_ + 1);
    const uint64_t base = weight_ * completion_[depth + 1];
    const uint64_t halting = mirrored_ ? 2 : 1;
    for (int w = 0; w < plain_writes + (new_symbol ? 1 : 0); ++w) {
      const uint64_t mult = w < plain_writes ? 1 : m - symbols_used_;
      *cell = static_cast<Symbol>(w);
      counts_->Record(out, length, base * mult, mirrored_);
      counts_->AddHaltingMachines(halting * base * mult);
    }
    *cell = old;
  }
  // Moving choices of the last undefined entry leave a complete machine
  // without a halting entry: it never halts.
  if (depth + 1 == space_.entries()) return;
  const int plain_states = options_.relabel ? states_used_ : n;
  const bool new_state = options_.relabel && states_used_ < n;
  const bool first_mirror = options_.mirror && depth == 0;
  for (int dir = first_mirror ? 1 : -1; dir <= 1; dir += 2) {
    for (int w = 0; w < plain_writes + (new_symbol ? 1 : 0); ++w) {
      const uint64_t wmult = w < plain_writes ? 1 : m - symbols_used_;
      for (int q = 0; q < plain_states + (new_state ? 1 : 0); ++q) {
        const uint64_t qmult = q < plain_states ? 1 : n - states_used_;
        const Choice choice{static_cast<Symbol>(w), static_cast<int8_t>(dir),
                            static_cast<uint8_t>(q)};
        if (forced && !(choice == (*forced_)[depth])) continue;
        TryChoice(entry, choice, wmult * qmult);
      }
    }
  }
}

void TreeEnumerator::TryChoice(int entry, const Choice& choice,
                               uint64_t multiplicity) {
  const int depth = defined_;
  // Save the run; children only grow [lo_, hi_].
  const int64_t lo = lo_, hi = hi_, pos = pos_;
  const uint32_t row = row_;
  const uint64_t steps = steps_, weight = weight_;
  const int symbols_used = symbols_used_, states_used = states_used_;
  const bool mirrored = mirrored_;
  Symbol* saved = &saved_tapes_[static_cast<size_t>(depth) * tape_.size()];
  std::memcpy(saved + lo, &tape_[lo], static_cast<size_t>(hi - lo + 1));

  table_[entry] = MachineSpace::Move(choice.write, choice.move, choice.next,
                                     space_.symbols());
  ++defined_;
  weight_ *= multiplicity;
  symbols_used_ = std::max<int>(symbols_used_, choice.write + 1);
  states_used_ = std::max<int>(states_used_, choice.next + 1);
  if (options_.mirror && depth == 0) mirrored_ = true;
  path_.push_back(choice);

  Simulate();

  path_.pop_back();
  std::fill(tape_.begin() + lo_, tape_.begin() + hi_ + 1, 0);
  std::memcpy(&tape_[lo], saved + lo, static_cast<size_t>(hi - lo + 1));
  table_[entry] = Transition{};
  --defined_;
  lo_ = lo;
  hi_ = hi;
  pos_ = pos;
  row_ = row;
  steps_ = steps;
  weight_ = weight;
  symbols_used_ = symbols_used;
  states_used_ = states_used;
  mirrored_ = mirrored;
}

}  // namespace kplan::ctm
