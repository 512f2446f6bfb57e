#include "core/planning/plan_search.h"

#include <algorithm>
#include <bit>
#include <cmath>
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
  const uint32_t root =
      nodes_.Add(SearchNode{bdm_.Empty(), SearchNode::kNoParent, start_ << 4});
  if (options_.mode == SearchMode::kPsi) nodes_.payload(root) = 0.0;
  open_.Push(0.0, root);
}

size_t PlanSearch::bytes_per_node() const {
  // Most open entries wait in a far bin; in a bucket they take 4 bytes.
  return sizeof(SearchNode) + OpenList::kFarEntryBytes +
         (options_.mode == SearchMode::kPsi ? sizeof(double) : 0);
}

size_t PlanSearch::MemoryBytes() const {
  return nodes_.bytes() + open_.bytes() + bdm_.chain_bytes();
}

SearchStats PlanSearch::stats() const {
  SearchStats s;
  s.nodes_expanded = expanded_;
  s.nodes_generated = static_cast<int64_t>(nodes_.size());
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

bool PlanSearch::Reserve(size_t extra) {
  const int64_t budget = options_.budget.max_memory_bytes;
  // Each child adds one node and completes at most one block.
  const bool grow_nodes = !nodes_.HasRoom(extra);
  const bool grow_chain = !bdm_.HasRoom(extra);
  if (budget > 0) {
    // Charge what this expansion may add in advance so the budget holds.
    const size_t projected =
        MemoryBytes() + (grow_nodes ? nodes_.chunk_bytes() : 0) +
        (grow_chain ? IncrementalBdm::kChainGrowthBytes : 0) +
        open_.growth_bound(extra);
    if (static_cast<int64_t>(projected) > budget) return false;
  }
  return (!grow_nodes || nodes_.Grow()) &&
         (!grow_chain || bdm_.ReserveBlocks(extra)) && open_.Reserve(extra);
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
    const uint32_t id = open_.top_node();
    const SearchNode node = nodes_[id];
    const uint32_t t = node.prefix.length;
    if (t == steps_) {
      open_.Pop();
      ++expanded_;
      Emit(id);
      if (options_.budget.max_results > 0 &&
          results_ >= options_.budget.max_results) {
        Stop(StopReason::kFoundK);
      }
      return StepStatus::kSolution;
    }
    const StateId s = node.state();
    const int ti = static_cast<int>(t);
    const uint64_t mask =
        mode == SearchMode::kPsi ? all_actions_ : dp_->OptimalMask(ti, s);
    if (!Reserve(CountActions(mask))) {
      Stop(StopReason::kMemoryLimit);
      return StepStatus::kStopped;
    }
    open_.Pop();
    // Most pops leave the top bucket as it is (94 % on eval1(60)), so the
    // next two nodes are known now. Fetching the one after next, and what
    // expanding the next one reads (it was fetched one expansion ago), while
    // this one is expanded hides cache misses that would stall the search.
    if (!open_.empty()) __builtin_prefetch(&nodes_[open_.top_node()]);
    ++expanded_;
    const bool child_terminal = t + 1 == steps_;
    const StateId* next_row = automaton_->NextRow(ti) + size_t{s} * m;
    // Children are made first and pushed after, so that the open list's
    // lookups for all of them are in flight at once.
    double child_priority[kMaxSearchActions];
    uint32_t child_ids[kMaxSearchActions];
    int children = 0;
    // Decreasing action order: with last-in-first-out ties, siblings of
    // equal priority come out in increasing action order.
    for (int a = m - 1; a >= 0; --a) {
      if (!((mask >> a) & 1)) continue;
      const StateId next = next_row[a];
      const uint32_t child_id = nodes_.Add(
          SearchNode{node.prefix, id, (next << 4) | static_cast<uint32_t>(a)});
      SearchNode& child = nodes_[child_id];
      bdm_.ExtendInPlace(child.prefix, static_cast<Symbol>(a));
      double p;
      if (mode == SearchMode::kCopsPaper) {
        p = bdm_.Cost(child.prefix);
      } else {
        double bound = child_terminal ? bdm_.Cost(child.prefix)
                                      : bound_->Bound(bdm_, child.prefix);
        if (mode == SearchMode::kPsi) {
          const double lost =
              std::max(0.0, dp_->Value(ti, s) - automaton_->Reward(ti, s, a) -
                                dp_->Value(ti + 1, next));
          const double regret = nodes_.payload(id) + lost;
          nodes_.payload(child_id) = regret;
          bound = regret + beta_ * bound;
        }
        p = std::max(bound, priority);
      }
      open_.Prefetch(p);
      child_priority[children] = p;
      child_ids[children++] = child_id;
    }
    for (int c = 0; c < children; ++c) {
      open_.Push(child_priority[c], child_ids[c]);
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
