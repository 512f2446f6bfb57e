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

absl::Status ValidateLimits(const SearchOptions& options,
                            const WorkLimits& limits) {
  if (options.max_results < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_results must be >= 0, got %d", options.max_results));
  }
  if (limits.max_nodes < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("max_nodes must be >= 0, got %d", limits.max_nodes));
  }
  if (limits.max_memory_bytes < 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_memory_bytes must be >= 0, got %d", limits.max_memory_bytes));
  }
  return absl::OkStatus();
}

// A search's actions are symbols of its table (Create checks), so at most
// kMaxAlphabet: they fit the bits a SearchNode keeps and a 16-bit mask (so
// a mask of all actions never shifts by 64).
constexpr int kMaxSearchActions = SearchNode::kActionMask + 1;
static_assert(kMaxAlphabet <= kMaxSearchActions && kMaxSearchActions <= 16);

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

absl::StatusOr<std::unique_ptr<PlanSearch>> PlanSearch::Create(
    std::shared_ptr<const Automaton> automaton,
    std::shared_ptr<const CtmTable> table, SearchOptions options,
    SearchCaches caches, WorkBudget* budget) {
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
  if (absl::Status s = ValidateLimits(
          options, budget != nullptr ? budget->limits() : WorkLimits{});
      !s.ok()) {
    return s;
  }
  const OrderTraits& traits = TraitsOf(options.mode);
  if (traits.uses_beta) {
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
  int64_t dp_charge = 0;
  if (dp == nullptr) {
    absl::StatusOr<DpSolution> solved =
        DpSolution::Solve(*automaton, options.dp, budget);
    if (!solved.ok()) return solved.status();
    dp = std::make_shared<const DpSolution>(*std::move(solved));
    if (budget != nullptr) {
      dp_charge = DpSolution::BytesFor(
          automaton->num_states(), automaton->horizon(),
          automaton->num_actions(), options.dp.keep_all_values);
    }
  } else if (dp->horizon() != automaton->horizon() ||
             dp->num_states() != automaton->num_states() ||
             dp->num_actions() != automaton->num_actions()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "dp must be solved for this automaton (T=%d, |S|=%d, |A|=%d), got "
        "T=%d, |S|=%d, |A|=%d",
        automaton->horizon(), automaton->num_states(), automaton->num_actions(),
        dp->horizon(), dp->num_states(), dp->num_actions()));
  }
  if (traits.needs_all_values && !dp->has_all_values()) {
    if (budget != nullptr) budget->Release(dp_charge);
    return absl::InvalidArgumentError(absl::StrFormat(
        "mode %s needs the DP's values at every step; solve it with "
        "DpOptions::keep_all_values = true",
        traits.description));
  }
  const uint32_t steps = static_cast<uint32_t>(automaton->steps());
  if (traits.needs_bound) {
    if (caches.bound == nullptr) {
      absl::StatusOr<CompletionBound> bound =
          CompletionBound::Create(table, options.bdm, steps);
      if (!bound.ok()) {
        if (budget != nullptr) budget->Release(dp_charge);
        return bound.status();
      }
      caches.bound = std::make_shared<const CompletionBound>(*std::move(bound));
    } else if (caches.bound->final_length() != steps) {
      if (budget != nullptr) budget->Release(dp_charge);
      return absl::InvalidArgumentError(absl::StrFormat(
          "bound must be built for final length horizon + 1 = %d, got %d",
          steps, caches.bound->final_length()));
    }
  }
  absl::StatusOr<IncrementalBdm> bdm = IncrementalBdm::Create(
      std::move(table), options.bdm, caches.chunk_pool.get());
  if (!bdm.ok()) {
    if (budget != nullptr) budget->Release(dp_charge);
    return bdm.status();
  }
  return std::unique_ptr<PlanSearch>(new PlanSearch(
      std::move(automaton), std::move(caches), *std::move(bdm),
      std::move(options), static_cast<StateId>(start), budget, dp_charge));
}

PlanSearch::PlanSearch(std::shared_ptr<const Automaton> automaton,
                       SearchCaches caches, IncrementalBdm bdm,
                       SearchOptions options, StateId start, WorkBudget* budget,
                       int64_t dp_charge)
    : chunk_pool_(std::move(caches.chunk_pool)),
      automaton_(std::move(automaton)),
      dp_(std::move(caches.dp)),
      bound_(std::move(caches.bound)),
      bdm_(std::move(bdm)),
      options_(std::move(options)),
      start_(start),
      steps_(static_cast<uint32_t>(automaton_->steps())),
      beta_(TraitsOf(options_.mode).uses_beta ? options_.beta : 0.0),
      order_inputs_{automaton_.get(),
                    dp_.get(),
                    &bdm_,
                    bound_.get(),
                    beta_,
                    (uint64_t{1} << automaton_->num_actions()) - 1},
      budget_(budget != nullptr ? budget : &own_budget_),
      max_nodes_(budget_->limits().max_nodes),
      dp_charge_(dp_charge),
      nodes_(TraitsOf(options_.mode).node_value, chunk_pool_.get()),
      open_(chunk_pool_.get()),
      start_time_(absl::Now()) {
  // The arena's first chunk is charged by the first expansion: reserved_ is
  // false until then.
  nodes_.Grow();
  open_.Push(0.0, ChildEntry(SearchNode::kNoParent,
                             SearchNode::StateAction(start_, 0)));
  generated_ = 1;
}

PlanSearch::~PlanSearch() { budget_->Release(charged_ + dp_charge_); }

size_t PlanSearch::bytes_per_node() const {
  // A node waits as an open entry (most of them in a far bin; 8.5 bytes in
  // a bucket) or, once expanded, is an arena node: never both at once.
  return std::max(sizeof(SearchNode) +
                      (TraitsOf(options_.mode).node_value ? sizeof(double) : 0),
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
  if (cancelled_.load(std::memory_order_relaxed)) {
    Stop(StopReason::kCancelled);
    return false;
  }
  // Steps that hand out a sequence may expand a single node: the budget is
  // polled by expansions, not by calls.
  if (expanded_ < next_check_) return true;
  next_check_ = expanded_ + kCheckInterval;
  if (absl::Status s = budget_->Check(); !s.ok()) {
    Stop(StopReasonOf(s));
    return false;
  }
  return true;
}

bool PlanSearch::ChargeAndReserve(size_t extra) {
  // The expanded node joins the arena; it and each child complete at most
  // one block (a child when its priority is computed, again when it is
  // expanded), and each child is an open entry.
  const bool grow_nodes = !nodes_.HasRoom(1);
  const bool grow_chain = !bdm_.HasRoom(extra + 1);
  if (budget_ != &own_budget_) {
    // Charge what this expansion may add in advance so the budget holds.
    const int64_t projected = static_cast<int64_t>(
        MemoryBytes() + (grow_nodes ? nodes_.chunk_bytes() : 0) +
        (grow_chain ? IncrementalBdm::kChainGrowthBytes : 0) +
        open_.growth_bound(extra));
    if (projected > charged_) {
      if (absl::Status s = budget_->Charge(projected - charged_, "the search");
          !s.ok()) {
        Stop(StopReasonOf(s));
        return false;
      }
      charged_ = projected;
    }
  }
  reserved_ = (!grow_nodes || nodes_.Grow()) &&
              (!grow_chain || bdm_.ReserveBlocks(extra + 1)) &&
              open_.Reserve(extra);
  if (!reserved_) Stop(StopReason::kMemoryLimit);  // out of memory or indices
  return reserved_;
}

void PlanSearch::Emit(uint32_t id) {
  const SearchNode& leaf = nodes_[id];
  PlanResult& r = solution_;
  r.rank = ++results_;
  // The path from the parent links: node t holds s_t and a_{t-1}.
  r.actions.resize(steps_);
  r.states.resize(size_t{steps_} + 1);
  uint32_t i = id;
  for (uint32_t t = steps_; t > 0; --t) {
    const SearchNode& node = nodes_[i];
    r.states[t] = node.state();
    r.actions[t - 1] = node.action();
    i = node.parent;
  }
  r.states[0] = nodes_[i].state();
  // Summed forward, as Automaton::Run does.
  double reward = 0;
  for (uint32_t t = 0; t < steps_; ++t) {
    reward += automaton_->Reward(static_cast<int>(t), r.states[t],
                                 static_cast<ActionId>(r.actions[t]));
  }
  r.reward = reward;
  r.complexity = bdm_.Cost(leaf.prefix);
  r.objective = r.reward - beta_ * r.complexity;
  r.nodes_expanded = expanded_;
  r.elapsed = absl::Now() - start_time_;
}

PlanSearch::StepStatus PlanSearch::Step() {
  return WithSearchOrder(options_.mode, [this](auto order) {
    return StepWith<typename decltype(order)::type>();
  });
}

template <typename Order>
PlanSearch::StepStatus PlanSearch::StepWith() {
  if (stop_reason_ != StopReason::kNone) return StepStatus::kStopped;
  if (!CheckLimits()) return StepStatus::kStopped;
  const Order order(order_inputs_);
  const int64_t max_nodes = max_nodes_;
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
    const StateId s = SearchNode::StateOf(state_action);
    const int ti = static_cast<int>(t);
    const bool terminal = t == steps_;
    const uint64_t mask = terminal ? 0 : order.Actions(ti, s);
    if (!Reserve(CountActions(mask))) return StepStatus::kStopped;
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
      const int a = SearchNode::ActionOf(state_action);
      bdm_.ExtendInPlace(node.prefix, static_cast<Symbol>(a));
      if constexpr (Order::kTraits.node_value) {
        // The same sum, in the same order, as the priority it was pushed with.
        nodes_.payload(id) = order.ChildValue(nodes_.payload(parent), ti - 1,
                                              from->state(), a, s);
      }
    } else if constexpr (Order::kTraits.node_value) {
      nodes_.payload(id) = 0.0;
    }
    if (terminal) {
      Emit(id);
      if (options_.max_results > 0 && results_ >= options_.max_results) {
        Stop(StopReason::kFoundK);
      }
      return StepStatus::kSolution;
    }
    const bool child_terminal = t + 1 == steps_;
    const StateId* next_row = automaton_->NextRow(ti) + size_t{s} * m;
    double value = 0;
    if constexpr (Order::kTraits.node_value) value = nodes_.payload(id);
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
      double child_value = 0;
      if constexpr (Order::kTraits.node_value) {
        child_value = order.ChildValue(value, ti, s, a, next);
      }
      const double p =
          order.Priority(node.prefix, a, child_terminal, priority, child_value);
      open_.Prefetch(p);
      child_priority[children] = p;
      child_entries[children++] =
          ChildEntry(id, SearchNode::StateAction(next, a));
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
