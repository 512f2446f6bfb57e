#include "core/planning/plan_search.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/planning/objective_bounds.h"

namespace kplan {
namespace {

absl::Status CheckBudget(const SearchBudget& budget) {
  if (budget.max_results < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_results must be >= 0, got %d", budget.max_results));
  }
  if (budget.max_nodes < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("max_nodes must be >= 0, got %d", budget.max_nodes));
  }
  if (budget.max_memory_bytes < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_memory_bytes must be >= 0, got %d", budget.max_memory_bytes));
  }
  return absl::OkStatus();
}

// A search's actions are symbols of its table (Create checks), so at most
// kMaxAlphabet: they fit the 4 bits a SearchNode keeps and a 16-bit mask.
constexpr int kMaxSearchActions = 16;
static_assert(kMaxAlphabet <= kMaxSearchActions);

// Open entries popped within the next kPrefetchDepth + 1 expansions whose
// parents are fetched ahead (most pops leave the top bucket in place, so
// they are known).
constexpr uint32_t kPrefetchDepth = 2;

// An open entry: a child not yet in the arena, as its parent's index and
// its own state and action (SearchNode's last two fields).
OpenList::Entry ChildEntry(uint32_t parent, uint32_t state_action) {
  return uint64_t{parent} << 32 | state_action;
}
uint32_t EntryParent(OpenList::Entry e) {
  return static_cast<uint32_t>(e >> 32);
}
uint32_t EntryStateAction(OpenList::Entry e) {
  return static_cast<uint32_t>(e);
}

// The number of actions in a mask of at most 16 bits, without the library
// call std::popcount becomes on a baseline x86-64 target.
size_t CountActions(uint64_t mask) {
  uint32_t x = static_cast<uint32_t>(mask);
  x -= (x >> 1) & 0x55555555u;
  x = (x & 0x33333333u) + ((x >> 2) & 0x33333333u);
  x = (x + (x >> 4)) & 0x0F0F0F0Fu;
  return (x * 0x01010101u) >> 24;
}

}  // namespace

std::string_view SearchModeName(SearchMode mode) {
  switch (mode) {
    case SearchMode::kCopsPaper:
      return "cops_paper";
    case SearchMode::kCopsExact:
      return "cops_exact";
    case SearchMode::kPsi:
      return "psi";
  }
  return "unknown";
}

absl::StatusOr<std::unique_ptr<PlanSearch>> PlanSearch::Create(
    std::shared_ptr<const Automaton> automaton,
    std::shared_ptr<const CtmTable> table, SearchOptions options,
    SearchCaches caches) {
  if (automaton == nullptr) {
    return absl::InvalidArgumentError("automaton must not be null");
  }
  if (table == nullptr) {
    return absl::InvalidArgumentError("table must not be null");
  }
  if (automaton->num_actions() > table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "table alphabet must be >= the number of actions %d, got %d (table "
        "%s)",
        automaton->num_actions(), table->alphabet(), table->name()));
  }
  if (absl::Status s = ValidateBdmConfig(options.bdm, *table); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckBudget(options.budget); !s.ok()) return s;
  if (options.mode == SearchMode::kPsi) {
    if (absl::Status s = CheckBeta(
            options.beta,
            MaxComplexityBits(*table, options.bdm, automaton->steps()),
            automaton->reward_bound(), "beta");
        !s.ok()) {
      return s;
    }
  }
  const int64_t start =
      options.start_state < 0 ? automaton->start_state() : options.start_state;
  if (absl::Status s = automaton->CheckStart(start, "start_state"); !s.ok()) {
    return s;
  }
  std::shared_ptr<const DpSolution>& dp = caches.dp;
  if (dp == nullptr) {
    absl::StatusOr<DpSolution> solved =
        DpSolution::Solve(*automaton, options.dp);
    if (!solved.ok()) return solved.status();
    dp = std::make_shared<const DpSolution>(*std::move(solved));
  } else if (dp->horizon() != automaton->horizon() ||
             dp->num_states() != automaton->num_states() ||
             dp->num_actions() != automaton->num_actions()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "dp must be solved for this automaton (T=%d, |S|=%d, |A|=%d), got "
        "T=%d, |S|=%d, |A|=%d",
        automaton->horizon(), automaton->num_states(), automaton->num_actions(),
        dp->horizon(), dp->num_states(), dp->num_actions()));
  }
  if (options.mode == SearchMode::kPsi && !dp->has_all_values()) {
    // The regret of each step reads V_t and V_{t+1} at every t.
    return absl::InvalidArgumentError(
        "mode psi (R - beta K) needs the DP's values at every step; solve it "
        "with DpOptions::keep_all_values = true");
  }
  const uint32_t steps = static_cast<uint32_t>(automaton->steps());
  if (options.mode != SearchMode::kCopsPaper) {
    if (caches.bound == nullptr) {
      absl::StatusOr<CompletionBound> bound =
          CompletionBound::Create(table, options.bdm, steps);
      if (!bound.ok()) return bound.status();
      caches.bound = std::make_shared<const CompletionBound>(*std::move(bound));
    } else if (caches.bound->final_length() != steps) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "bound must be built for final length horizon + 1 = %d, got %d",
          steps, caches.bound->final_length()));
    }
  }
  absl::StatusOr<IncrementalBdm> bdm = IncrementalBdm::Create(
      std::move(table), options.bdm, caches.chunk_pool.get());
  if (!bdm.ok()) return bdm.status();
  return std::unique_ptr<PlanSearch>(
      new PlanSearch(std::move(automaton), std::move(caches), *std::move(bdm),
                     std::move(options), static_cast<StateId>(start)));
}

PlanSearch::PlanSearch(std::shared_ptr<const Automaton> automaton,
                       SearchCaches caches, IncrementalBdm bdm,
                       SearchOptions options, StateId start)
    : chunk_pool_(std::move(caches.chunk_pool)),
      automaton_(std::move(automaton)),
      dp_(std::move(caches.dp)),
      bound_(std::move(caches.bound)),
      bdm_(std::move(bdm)),
      options_(std::move(options)),
      start_(start),
      steps_(static_cast<uint32_t>(automaton_->steps())),
      all_actions_(automaton_->num_actions() >= 64
                       ? ~uint64_t{0}
                       : (uint64_t{1} << automaton_->num_actions()) - 1),
      beta_(options_.mode == SearchMode::kPsi ? options_.beta : 0.0),
      nodes_(options_.mode == SearchMode::kPsi, chunk_pool_.get()),
      open_(chunk_pool_.get()),
      start_time_(absl::Now()) {
  nodes_.Grow();
  open_.Push(0.0, ChildEntry(SearchNode::kNoParent, start_ << 4));
  generated_ = 1;
}

size_t PlanSearch::bytes_per_node() const {
  // A node waits as an open entry (most of them in a far bin; 8.5 bytes in
  // a bucket) or, once expanded, is an arena node: never both at once.
  return std::max(sizeof(SearchNode) +
                      (options_.mode == SearchMode::kPsi ? sizeof(double) : 0),
                  OpenList::kFarEntryBytes);
}

size_t PlanSearch::MemoryBytes() const {
  return nodes_.bytes() + open_.bytes() + bdm_.chain_bytes();
}

SearchStats PlanSearch::stats() const {
  SearchStats s;
  s.nodes_expanded = expanded_;
  s.nodes_generated = generated_;
  s.results = results_;
  s.open = static_cast<int64_t>(open_.size());
  s.memory_bytes = static_cast<int64_t>(MemoryBytes());
  s.elapsed = absl::Now() - start_time_;
  return s;
}

bool PlanSearch::CheckLimits() {
  if (cancelled_.load(std::memory_order_relaxed) ||
      (options_.budget.cancel != nullptr &&
       options_.budget.cancel->load(std::memory_order_relaxed))) {
    Stop(StopReason::kCancelled);
    return false;
  }
  if (options_.budget.deadline != absl::InfiniteFuture() &&
      absl::Now() >= options_.budget.deadline) {
    Stop(StopReason::kDeadline);
    return false;
  }
  return true;
}

bool PlanSearch::ChargeAndReserve(size_t extra) {
  const int64_t budget = options_.budget.max_memory_bytes;
  // The expanded node joins the arena; it and each child complete at most
  // one block (a child when its priority is computed, again when it is
  // expanded), and each child is an open entry.
  const bool grow_nodes = !nodes_.HasRoom(1);
  const bool grow_chain = !bdm_.HasRoom(extra + 1);
  if (budget > 0) {
    // Charge what this expansion may add in advance so the budget holds.
    const size_t projected =
        MemoryBytes() + (grow_nodes ? nodes_.chunk_bytes() : 0) +
        (grow_chain ? IncrementalBdm::kChainGrowthBytes : 0) +
        open_.growth_bound(extra);
    if (static_cast<int64_t>(projected) > budget) return false;
  }
  charged_ = (!grow_nodes || nodes_.Grow()) &&
             (!grow_chain || bdm_.ReserveBlocks(extra + 1)) &&
             open_.Reserve(extra);
  return charged_;
}

double PlanSearch::ChildRegret(uint32_t parent, StateId s, int t, int a,
                               StateId next) {
  const double lost =
      std::max(0.0, dp_->Value(t, s) - automaton_->Reward(t, s, a) -
                        dp_->Value(t + 1, next));
  return nodes_.payload(parent) + lost;
}

void PlanSearch::Emit(uint32_t id) {
  const SearchNode leaf = nodes_[id];
  PlanResult& r = solution_;
  r.rank = ++results_;
  r.actions.assign(steps_, 0);
  uint32_t i = id;
  for (uint32_t t = steps_; t > 0; --t) {
    r.actions[t - 1] = nodes_[i].action();
    i = nodes_[i].parent;
  }
  absl::StatusOr<double> reward = automaton_->Run(start_, r.actions, &r.states);
  r.reward = reward.ok() ? *reward : 0.0;
  r.complexity = bdm_.Cost(leaf.prefix);
  r.objective = r.reward - beta_ * r.complexity;
  r.nodes_expanded = expanded_;
  r.elapsed = absl::Now() - start_time_;
}

PlanSearch::StepStatus PlanSearch::Step() {
  if (stop_reason_ != StopReason::kNone) return StepStatus::kStopped;
  if (!CheckLimits()) return StepStatus::kStopped;
  const SearchMode mode = options_.mode;
  const int64_t max_nodes = options_.budget.max_nodes;
  const int m = automaton_->num_actions();
  for (int iteration = 0; iteration < kCheckInterval; ++iteration) {
    if (open_.empty()) {
      Stop(StopReason::kExhausted);
      return StepStatus::kStopped;
    }
    if (max_nodes > 0 && expanded_ >= max_nodes) {
      Stop(StopReason::kNodeLimit);
      return StepStatus::kStopped;
    }
    const double priority = open_.top_priority();
    const OpenList::Entry entry = open_.top_entry();
    const uint32_t parent = EntryParent(entry);
    const uint32_t state_action = EntryStateAction(entry);
    const bool root = parent == SearchNode::kNoParent;
    // The parent's node was fetched ahead (below); the child is made from it
    // only now, so children never expanded take no arena node.
    const SearchNode* from = root ? nullptr : &nodes_[parent];
    const uint32_t t = root ? 0 : from->prefix.length + 1;
    const StateId s = state_action >> 4;
    const int ti = static_cast<int>(t);
    const bool terminal = t == steps_;
    const uint64_t mask = terminal                   ? 0
                          : mode == SearchMode::kPsi ? all_actions_
                                                     : dp_->OptimalMask(ti, s);
    if (!Reserve(CountActions(mask))) {
      Stop(StopReason::kMemoryLimit);
      return StepStatus::kStopped;
    }
    open_.Pop();
    // Most pops leave the top bucket in place (94 % on eval1(60)), so the
    // next entries are known now: their parents are fetched while this one
    // is expanded. A 40-byte node straddles two cache lines in half the
    // slots, so both are fetched.
    for (uint32_t depth = 0;
         depth <= kPrefetchDepth && open_.has_below_top(depth); ++depth) {
      const uint32_t ahead = EntryParent(open_.entry_below_top(depth));
      if (ahead == SearchNode::kNoParent) break;
      const char* line = reinterpret_cast<const char*>(&nodes_[ahead]);
      __builtin_prefetch(line);
      __builtin_prefetch(line + sizeof(SearchNode) - 1);
    }
    ++expanded_;
    const uint32_t id = nodes_.AddUninitialized();
    SearchNode& node = nodes_[id];
    // Copied whole as two 16-byte halves: a copy of the 30 bytes that hold
    // fields (what assigning a temporary compiles to) overlaps them, and
    // ExtendInPlace's loads would then straddle two stores.
    if (root) {
      node.prefix = bdm_.Empty();
    } else {
      std::memcpy(&node.prefix, &from->prefix, sizeof(BdmPrefix));
    }
    node.parent = parent;
    node.state_action = state_action;
    if (!root) {
      const int a = static_cast<int>(state_action & 0xF);
      bdm_.ExtendInPlace(node.prefix, static_cast<Symbol>(a));
      if (mode == SearchMode::kPsi) {
        // The same sum, in the same order, as the priority it was pushed with.
        nodes_.payload(id) = ChildRegret(parent, from->state(), ti - 1, a, s);
      }
    } else if (mode == SearchMode::kPsi) {
      nodes_.payload(id) = 0.0;
    }
    if (terminal) {
      Emit(id);
      if (options_.budget.max_results > 0 &&
          results_ >= options_.budget.max_results) {
        Stop(StopReason::kFoundK);
      }
      return StepStatus::kSolution;
    }
    const bool child_terminal = t + 1 == steps_;
    const StateId* next_row = automaton_->NextRow(ti) + size_t{s} * m;
    // Children are scored first and pushed after, so that the open list's
    // lookups for all of them are in flight at once.
    double child_priority[kMaxSearchActions];
    OpenList::Entry child_entries[kMaxSearchActions];
    int children = 0;
    // Decreasing action order: with last-in-first-out ties, siblings of
    // equal priority come out in increasing action order.
    for (int a = m - 1; a >= 0; --a) {
      if (!((mask >> a) & 1)) continue;
      const StateId next = next_row[a];
      double p;
      if (mode == SearchMode::kCopsPaper) {
        p = bdm_.ExtensionCost(node.prefix, static_cast<Symbol>(a));
      } else {
        BdmPrefix child = node.prefix;
        bdm_.ExtendInPlace(child, static_cast<Symbol>(a));
        double bound =
            child_terminal ? bdm_.Cost(child) : bound_->Bound(bdm_, child);
        if (mode == SearchMode::kPsi) {
          bound = ChildRegret(id, s, ti, a, next) + beta_ * bound;
        }
        p = std::max(bound, priority);
      }
      open_.Prefetch(p);
      child_priority[children] = p;
      child_entries[children++] =
          ChildEntry(id, (next << 4) | static_cast<uint32_t>(a));
    }
    generated_ += children;
    for (int c = 0; c < children; ++c) {
      open_.Push(child_priority[c], child_entries[c]);
    }
  }
  return StepStatus::kInProgress;
}

std::optional<PlanResult> PlanSearch::Next() {
  while (true) {
    switch (Step()) {
      case StepStatus::kInProgress:
        continue;
      case StepStatus::kSolution:
        return solution_;
      case StepStatus::kStopped:
        return std::nullopt;
    }
  }
}

StopReason PlanSearch::Run(
    const std::function<bool(const PlanResult&)>& on_result) {
  while (true) {
    const StepStatus status = Step();
    if (status == StepStatus::kStopped) return stop_reason_;
    if (status == StepStatus::kSolution && !on_result(solution_)) {
      if (stop_reason_ == StopReason::kNone) Stop(StopReason::kCancelled);
      return stop_reason_;
    }
  }
}

}  // namespace kplan
