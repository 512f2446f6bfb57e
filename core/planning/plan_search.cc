#include "core/planning/plan_search.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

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

// Grows `v` so that `extra` more elements fit, doubling but staying within
// `room` more bytes. False if that is impossible.
template <typename T>
bool GrowWithin(std::vector<T>& v, size_t extra, int64_t room) {
  const size_t need = v.size() + extra;
  if (need <= v.capacity()) return true;
  size_t target = std::max<size_t>({need, 2 * v.capacity(), 1024});
  if (room >= 0) {
    const size_t fit = v.capacity() + static_cast<size_t>(room) / sizeof(T);
    target = std::min(target, fit);
    if (target < need) return false;
  }
  v.reserve(target);
  return true;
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
    std::shared_ptr<const DpSolution> dp) {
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
  if (options.mode == SearchMode::kPsi &&
      !(std::isfinite(options.beta) && options.beta >= 0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "beta must be finite and >= 0, got %g", options.beta));
  }
  const int64_t start = options.start_state < 0 ? automaton->start_state()
                                                : options.start_state;
  if (absl::Status s = automaton->CheckStart(start, "start_state"); !s.ok()) {
    return s;
  }
  if (dp == nullptr) {
    absl::StatusOr<DpSolution> solved = DpSolution::Solve(*automaton,
                                                          options.dp);
    if (!solved.ok()) return solved.status();
    dp = std::make_shared<const DpSolution>(*std::move(solved));
  } else if (dp->horizon() != automaton->horizon() ||
             dp->num_states() != automaton->num_states() ||
             dp->num_actions() != automaton->num_actions()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "dp must be solved for this automaton (T=%d, |S|=%d, |A|=%d), got "
        "T=%d, |S|=%d, |A|=%d",
        automaton->horizon(), automaton->num_states(),
        automaton->num_actions(), dp->horizon(), dp->num_states(),
        dp->num_actions()));
  }
  absl::StatusOr<IncrementalBdm> bdm =
      IncrementalBdm::Create(std::move(table), options.bdm);
  if (!bdm.ok()) return bdm.status();
  return std::unique_ptr<PlanSearch>(
      new PlanSearch(std::move(automaton), std::move(dp), *std::move(bdm),
                     std::move(options), static_cast<StateId>(start)));
}

PlanSearch::PlanSearch(std::shared_ptr<const Automaton> automaton,
                       std::shared_ptr<const DpSolution> dp,
                       IncrementalBdm bdm, SearchOptions options,
                       StateId start)
    : automaton_(std::move(automaton)),
      dp_(std::move(dp)),
      bdm_(std::move(bdm)),
      options_(std::move(options)),
      start_(start),
      steps_(static_cast<uint32_t>(automaton_->steps())),
      all_actions_((uint64_t{1} << automaton_->num_actions()) - 1),
      beta_(options_.mode == SearchMode::kPsi ? options_.beta : 0.0),
      start_time_(absl::Now()) {
  nodes_.reserve(1024);
  open_.reserve(1024);
  nodes_.push_back(SearchNode{bdm_.Empty(), kNoParent, start_ << 4});
  if (options_.mode == SearchMode::kPsi) {
    regret_.reserve(1024);
    regret_.push_back(0.0);
  }
  open_.Push(OpenList::MakeEntry(0.0, 0, 0));
}

size_t PlanSearch::bytes_per_node() const {
  return sizeof(SearchNode) + sizeof(OpenEntry) +
         (options_.mode == SearchMode::kPsi ? sizeof(double) : 0);
}

size_t PlanSearch::MemoryBytes() const {
  return nodes_.capacity() * sizeof(SearchNode) + open_.bytes() +
         regret_.capacity() * sizeof(double) + bdm_.chain_bytes();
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
  if (nodes_.size() + extra <= nodes_.capacity() &&
      open_.size() + extra <= open_.capacity() &&
      (regret_.empty() || regret_.size() + extra <= regret_.capacity())) {
    return true;
  }
  if (nodes_.size() + extra > size_t{kNoParent}) return false;
  const int64_t budget = options_.budget.max_memory_bytes;
  auto room = [&]() -> int64_t {
    if (budget == 0) return -1;
    return std::max<int64_t>(0, budget - static_cast<int64_t>(MemoryBytes()));
  };
  if (!GrowWithin(nodes_, extra, room())) return false;
  if (open_.size() + extra > open_.capacity()) {
    const size_t need = open_.size() + extra;
    size_t target = std::max<size_t>({need, 2 * open_.capacity(), 1024});
    const int64_t r = room();
    if (r >= 0) {
      target = std::min(target,
                        open_.capacity() + static_cast<size_t>(r) /
                                               sizeof(OpenEntry));
      if (target < need) return false;
    }
    open_.reserve(target);
  }
  if (!regret_.empty() && !GrowWithin(regret_, extra, room())) return false;
  return true;
}

void PlanSearch::Emit(uint32_t id) {
  const SearchNode& leaf = nodes_[id];
  PlanResult& r = solution_;
  r.rank = ++results_;
  r.actions.assign(steps_, 0);
  uint32_t i = id;
  for (uint32_t t = steps_; t > 0; --t) {
    r.actions[t - 1] = static_cast<int>(nodes_[i].state_action & 0xF);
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
  for (int iteration = 0; iteration < kCheckInterval; ++iteration) {
    if (open_.empty()) {
      Stop(StopReason::kExhausted);
      return StepStatus::kStopped;
    }
    if (max_nodes > 0 && expanded_ >= max_nodes) {
      Stop(StopReason::kNodeLimit);
      return StepStatus::kStopped;
    }
    const OpenEntry entry = open_.top();
    const uint32_t id = entry.node();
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
    const StateId s = node.state_action >> 4;
    uint64_t mask = mode == SearchMode::kPsi
                        ? all_actions_
                        : dp_->OptimalMask(static_cast<int>(t), s);
    if (!Reserve(static_cast<size_t>(std::popcount(mask)))) {
      Stop(StopReason::kMemoryLimit);
      return StepStatus::kStopped;
    }
    open_.Pop();
    ++expanded_;
    const uint32_t child_depth = t + 1;
    const bool child_terminal = child_depth == steps_;
    const int ti = static_cast<int>(t);
    while (mask != 0) {
      const int a = std::countr_zero(mask);
      mask &= mask - 1;
      const StateId next = automaton_->Next(ti, s, static_cast<ActionId>(a));
      const uint32_t child_id = static_cast<uint32_t>(nodes_.size());
      nodes_.push_back(SearchNode{bdm_.Extend(node.prefix, static_cast<Symbol>(a)),
                                  id, (next << 4) | static_cast<uint32_t>(a)});
      const BdmPrefix& p = nodes_.back().prefix;
      double priority;
      if (mode == SearchMode::kCopsPaper) {
        priority = bdm_.Cost(p);
      } else {
        double bound =
            child_terminal ? bdm_.Cost(p) : bdm_.LowerBound(p, steps_);
        if (mode == SearchMode::kPsi) {
          const double lost =
              std::max(0.0, dp_->Value(ti, s) -
                                automaton_->Reward(ti, s, a) -
                                dp_->Value(ti + 1, next));
          const double regret = regret_[id] + lost;
          regret_.push_back(regret);
          bound = regret + beta_ * bound;
        }
        priority = std::max(bound, entry.priority);
      }
      open_.Push(OpenList::MakeEntry(priority, child_depth, child_id));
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
