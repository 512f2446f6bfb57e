#include "core/planning/scap.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/complexity/incremental_bdm.h"
#include "core/complexity/symbols.h"
#include "core/planning/completion_bound.h"
#include "core/planning/objective_bounds.h"

namespace kplan {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// Transition and reward rows of the steps of one stage.
struct StageRows {
  int m = 0;
  int length = 0;
  const StateId* next[StageClasses::kMaxLength];
  const double* reward[StageClasses::kMaxLength];
};

StageRows RowsOf(const Automaton& automaton, int t0, int length) {
  StageRows rows;
  rows.m = automaton.num_actions();
  rows.length = length;
  for (int d = 0; d < length; ++d) {
    rows.next[d] = automaton.NextRow(t0 + d);
    rows.reward[d] = automaton.RewardRow(t0 + d);
  }
  return rows;
}

// Plain DP inside a stage. upper[d * n + x] = U_d(x), the best reward from
// step d of the stage in state x plus V_{k+1} at its end (U_l = V_{k+1});
// order[(d * n + x) * m ..] = actions by decreasing r + U_{d+1} (lowest
// action among exact ties). value[s] = U_0(s) and choice[s] = the greedy
// maximiser (lowest action among exact ties at every step).
struct StageBounds {
  std::vector<double> upper;
  std::vector<uint8_t> order;
};

absl::Status SolveUnconstrained(const StageRows& rows, int num_states,
                                const double* v_next, double* value,
                                SequenceCode* choice, WorkBudget* budget,
                                StageBounds* bounds = nullptr) {
  BudgetTicker ticker(budget, 1024);
  const int m = rows.m;
  const int l = rows.length;
  const size_t n = static_cast<size_t>(num_states);
  std::vector<double> local;
  std::vector<double>& upper = bounds != nullptr ? bounds->upper : local;
  upper.assign((l + 1) * n, 0.0);
  std::copy(v_next, v_next + n, upper.begin() + l * n);
  if (bounds != nullptr) bounds->order.assign(l * n * m, 0);
  double q[16];
  for (int d = l - 1; d >= 0; --d) {
    const double* below = &upper[(d + 1) * n];
    for (size_t s = 0; s < n; ++s) {
      if (!ticker.Tick()) return ticker.status();
      double best = kNegInf;
      for (int a = 0; a < m; ++a) {
        const size_t i = s * m + a;
        q[a] = rows.reward[d][i] + below[rows.next[d][i]];
        best = std::max(best, q[a]);
      }
      upper[d * n + s] = best;
      if (bounds != nullptr) {
        uint8_t* o = &bounds->order[(d * n + s) * m];
        for (int a = 0; a < m; ++a) o[a] = static_cast<uint8_t>(a);
        std::stable_sort(o, o + m,
                         [&](uint8_t x, uint8_t y) { return q[x] > q[y]; });
      }
    }
  }
  for (size_t s = 0; s < n; ++s) {
    if (!ticker.Tick()) return ticker.status();
    value[s] = upper[s];
    SequenceCode code = 0;
    StateId x = static_cast<StateId>(s);
    for (int d = 0; d < l; ++d) {
      const double* below = &upper[(d + 1) * n];
      int arg = 0;
      double best = kNegInf;
      for (int a = 0; a < m; ++a) {
        const size_t i = size_t{x} * m + a;
        const double v = rows.reward[d][i] + below[rows.next[d][i]];
        if (v > best) {
          best = v;
          arg = a;
        }
      }
      code = (code << 4) | static_cast<SequenceCode>(arg);
      x = rows.next[d][size_t{x} * m + arg];
    }
    choice[s] = code;
  }
  return absl::OkStatus();
}

// Branch and bound over the trie of an admissible set from one state: a
// subtree is skipped once the reward so far plus U_d cannot beat the best
// found; children are tried by decreasing r + U_{d+1}.
class TrieScan {
 public:
  TrieScan(const StageRows& rows, const AdmissibleSet& set,
           const StageBounds& bounds, size_t num_states, BudgetTicker* ticker)
      : ticker_(ticker),
        rows_(rows),
        trie_(set.trie().empty() ? nullptr : set.trie().data()),
        bounds_(bounds),
        n_(num_states),
        m_(rows.m),
        l_(rows.length) {}

  // False if the budget stopped the scan (value and choice are then unset).
  bool Run(StateId s, double* value, SequenceCode* choice) {
    best_ = kNegInf;
    best_code_ = 0;
    if (trie_ != nullptr) Visit(0, 0, s, 0.0, 0);
    if (stopped_) return false;
    *value = best_;
    *choice = best_code_;
    return true;
  }

 private:
  void Visit(uint32_t node, int d, StateId x, double reward,
             SequenceCode code) {
    if (stopped_ || !ticker_->Tick()) {
      stopped_ = true;
      return;
    }
    const uint8_t* order = &bounds_.order[(d * n_ + x) * m_];
    const double* below = &bounds_.upper[(d + 1) * n_];
    const uint32_t* children = trie_ + size_t{node} * m_;
    for (int k = 0; k < m_; ++k) {
      const int a = order[k];
      const uint32_t child = children[a];
      if (child == 0) continue;
      const size_t i = size_t{x} * m_ + a;
      const StateId y = rows_.next[d][i];
      const double r = reward + rows_.reward[d][i];
      if (r + below[y] <= best_) {
        // Later children are no better by the order: stop here.
        return;
      }
      const SequenceCode c = (code << 4) | static_cast<SequenceCode>(a);
      if (d + 1 == l_) {
        best_ = r + below[y];
        best_code_ = c;
      } else {
        Visit(child, d + 1, y, r, c);
      }
    }
  }

  BudgetTicker* ticker_;
  bool stopped_ = false;
  const StageRows& rows_;
  const uint32_t* trie_;
  const StageBounds& bounds_;
  size_t n_;
  int m_;
  int l_;
  double best_ = kNegInf;
  SequenceCode best_code_ = 0;
};

// Branch and bound over A^l for the soft objective from one state.
class SoftScan {
 public:
  SoftScan(const StageRows& rows, const StageBounds& bounds,
           const CompletionBound& bound, IncrementalBdm& bdm, double beta,
           size_t num_states, BudgetTicker* ticker)
      : ticker_(ticker),
        rows_(rows),
        bounds_(bounds),
        bound_(bound),
        bdm_(bdm),
        beta_(beta),
        n_(num_states),
        m_(rows.m),
        l_(rows.length) {}

  // incumbent: value and code of a known sequence (the greedy one).
  // False if the budget stopped the scan.
  bool Run(StateId s, double incumbent, SequenceCode incumbent_code,
           double* value, SequenceCode* choice) {
    if (bdm_.chain_size() > (size_t{1} << 20)) bdm_.Clear();
    best_ = incumbent;
    best_code_ = incumbent_code;
    const BdmPrefix root = bdm_.Empty();
    Visit(0, s, 0.0, root, bound_.Bound(bdm_, root), 0);
    if (stopped_) return false;
    *value = best_;
    *choice = best_code_;
    return true;
  }

 private:
  void Visit(int d, StateId x, double reward, const BdmPrefix& prefix,
             double prefix_bound, SequenceCode code) {
    if (stopped_ || !ticker_->Tick()) {
      stopped_ = true;
      return;
    }
    const uint8_t* order = &bounds_.order[(d * n_ + x) * m_];
    const double* below = &bounds_.upper[(d + 1) * n_];
    for (int k = 0; k < m_; ++k) {
      const int a = order[k];
      const size_t i = size_t{x} * m_ + a;
      const StateId y = rows_.next[d][i];
      const double r = reward + rows_.reward[d][i];
      // Children come by decreasing r + U; none can do better than this
      // with the parent's complexity bound.
      if (r + below[y] - beta_ * prefix_bound <= best_) return;
      const BdmPrefix child = bdm_.Extend(prefix, static_cast<Symbol>(a));
      const SequenceCode c = (code << 4) | static_cast<SequenceCode>(a);
      if (d + 1 == l_) {
        const double v = r + below[y] - beta_ * bdm_.Cost(child);
        if (v > best_) {
          best_ = v;
          best_code_ = c;
        }
        continue;
      }
      const double child_bound =
          std::max(prefix_bound, bound_.Bound(bdm_, child));
      if (r + below[y] - beta_ * child_bound <= best_) continue;
      Visit(d + 1, y, r, child, child_bound, c);
    }
  }

  BudgetTicker* ticker_;
  bool stopped_ = false;
  const StageRows& rows_;
  const StageBounds& bounds_;
  const CompletionBound& bound_;
  IncrementalBdm& bdm_;
  double beta_;
  size_t n_;
  int m_;
  int l_;
  double best_ = kNegInf;
  SequenceCode best_code_ = 0;
};

// Picks, for every stage, the entry of `items` of the stage's length: items
// are per stage when there are as many as stages, else matched by length.
template <typename T>
absl::StatusOr<std::vector<const T*>> MatchStages(
    absl::Span<const T* const> items, const std::vector<int>& lengths,
    int num_actions, const char* what) {
  std::vector<const T*> out(lengths.size(), nullptr);
  for (size_t k = 0; k < lengths.size(); ++k) {
    if (items.size() == lengths.size()) {
      out[k] = items[k];
    } else {
      for (const T* item : items) {
        if (item != nullptr && item->length() == lengths[k]) {
          out[k] = item;
          break;
        }
      }
    }
    if (out[k] == nullptr || out[k]->length() != lengths[k]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s for stage %d must have length %d, got %s", what, k, lengths[k],
          out[k] == nullptr ? "none" : std::to_string(out[k]->length())));
    }
    if (out[k]->num_actions() != num_actions) {
      return absl::InvalidArgumentError(
          absl::StrFormat("%s for stage %d must be over %d actions, got %d",
                          what, k, num_actions, out[k]->num_actions()));
    }
  }
  return out;
}

absl::Status CheckCommon(const Automaton& automaton, int stage_length) {
  if (stage_length < 1 || stage_length > StageClasses::kMaxLength) {
    return absl::InvalidArgumentError(
        absl::StrFormat("stage_length must be in 1..%d, got %d",
                        StageClasses::kMaxLength, stage_length));
  }
  if (automaton.num_actions() > 15) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "SCAP packs actions in 4 bits: num_actions must be <= 15, got %d",
        automaton.num_actions()));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status ScapSolver::CheckShape(const Automaton& automaton,
                                    int stage_length) {
  return CheckCommon(automaton, stage_length);
}

std::vector<int> StageLengths(int steps, int stage_length) {
  std::vector<int> out(steps / stage_length, stage_length);
  if (steps % stage_length != 0) out.push_back(steps % stage_length);
  return out;
}

namespace {

// Memory of the solution and of one stage's bounds, charged before solving.
absl::Status ChargeSolve(WorkBudget* budget, const Automaton& automaton,
                         const std::vector<int>& lengths) {
  const int64_t n = automaton.num_states();
  const int64_t stages = static_cast<int64_t>(lengths.size());
  const int64_t l = *std::max_element(lengths.begin(), lengths.end());
  const int64_t m = automaton.num_actions();
  const int64_t bytes = (stages + 1) * n * 8 + stages * n * 8 +
                        (l + 1) * n * 8 + l * n * m + 2 * n * 8;
  return ChargeBudget(budget, bytes, "SCAP values");
}

}  // namespace

absl::StatusOr<ScapSolution> ScapSolver::SolveHard(
    const Automaton& automaton, int stage_length,
    absl::Span<const AdmissibleSet* const> sets, WorkBudget* budget) {
  if (absl::Status s = CheckCommon(automaton, stage_length); !s.ok()) {
    return s;
  }
  const std::vector<int> lengths =
      StageLengths(automaton.steps(), stage_length);
  absl::StatusOr<std::vector<const AdmissibleSet*>> per_stage =
      MatchStages(sets, lengths, automaton.num_actions(), "admissible set");
  if (!per_stage.ok()) return per_stage.status();
  if (absl::Status s = ChargeSolve(budget, automaton, lengths); !s.ok()) {
    return s;
  }
  ScapSolution sol;
  sol.num_states_ = automaton.num_states();
  sol.lengths_ = lengths;
  sol.betas_.assign(lengths.size(), 0.0);
  const size_t n = static_cast<size_t>(sol.num_states_);
  const int stages = static_cast<int>(lengths.size());
  sol.values_.assign((stages + 1) * n, 0.0);
  sol.choice_.assign(stages * n, 0);
  int t = 0;
  for (int k = 0; k < stages; ++k) {
    sol.starts_.push_back(t);
    t += lengths[k];
  }
  for (int k = stages - 1; k >= 0; --k) {
    const StageRows rows = RowsOf(automaton, sol.starts_[k], lengths[k]);
    const double* v_next = &sol.values_[(k + 1) * n];
    double* value = &sol.values_[k * n];
    SequenceCode* choice = &sol.choice_[k * n];
    const AdmissibleSet& set = *(*per_stage)[k];
    if (set.all()) {
      if (absl::Status s = SolveUnconstrained(rows, sol.num_states_, v_next,
                                              value, choice, budget);
          !s.ok()) {
        return s;
      }
    } else {
      StageBounds bounds;
      std::vector<double> unconstrained(n);
      std::vector<SequenceCode> unused(n);
      if (absl::Status s = SolveUnconstrained(rows, sol.num_states_, v_next,
                                              unconstrained.data(),
                                              unused.data(), budget, &bounds);
          !s.ok()) {
        return s;
      }
      BudgetTicker ticker(budget);
      TrieScan scan(rows, set, bounds, n, &ticker);
      for (size_t s = 0; s < n; ++s) {
        if (!scan.Run(static_cast<StateId>(s), &value[s], &choice[s])) break;
      }
      if (absl::Status s = CheckBudget(budget); !s.ok()) return s;
    }
  }
  return sol;
}

absl::StatusOr<ScapSolution> ScapSolver::SolveSoft(
    const Automaton& automaton, int stage_length,
    std::shared_ptr<const CtmTable> table, BdmConfig config,
    absl::Span<const double> betas, WorkBudget* budget) {
  if (absl::Status s = CheckCommon(automaton, stage_length); !s.ok()) {
    return s;
  }
  if (table == nullptr) return absl::InvalidArgumentError("table is missing");
  if (automaton.num_actions() > table->alphabet()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "table alphabet must be >= the number of actions %d, got %d",
        automaton.num_actions(), table->alphabet()));
  }
  absl::StatusOr<BdmEstimator> estimator = BdmEstimator::Create(table, config);
  if (!estimator.ok()) return estimator.status();
  const std::vector<int> lengths =
      StageLengths(automaton.steps(), stage_length);
  if (betas.size() != 1 && betas.size() != lengths.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "betas must have 1 or %d (one per stage) entries, got %d",
        lengths.size(), betas.size()));
  }
  if (absl::Status s = ChargeSolve(budget, automaton, lengths); !s.ok()) {
    return s;
  }
  ScapSolution sol;
  sol.num_states_ = automaton.num_states();
  sol.lengths_ = lengths;
  for (size_t k = 0; k < lengths.size(); ++k) {
    const double beta = betas.size() == 1 ? betas[0] : betas[k];
    if (absl::Status s =
            CheckBeta(beta, MaxComplexityBits(*table, config, lengths[k]),
                      automaton.reward_bound(),
                      absl::StrFormat("betas[%d]", betas.size() == 1 ? 0 : k));
        !s.ok()) {
      return s;
    }
    sol.betas_.push_back(beta);
  }
  // One bound per distinct stage length.
  std::vector<std::unique_ptr<CompletionBound>> bound_of(
      StageClasses::kMaxLength + 1);
  for (int len : lengths) {
    if (bound_of[len] != nullptr) continue;
    absl::StatusOr<CompletionBound> b =
        CompletionBound::Create(table, config, static_cast<uint32_t>(len));
    if (!b.ok()) return b.status();
    bound_of[len] = std::make_unique<CompletionBound>(*std::move(b));
  }
  absl::StatusOr<IncrementalBdm> bdm = IncrementalBdm::Create(table, config);
  if (!bdm.ok()) return bdm.status();
  const size_t n = static_cast<size_t>(sol.num_states_);
  const int stages = static_cast<int>(lengths.size());
  sol.values_.assign((stages + 1) * n, 0.0);
  sol.choice_.assign(stages * n, 0);
  int t = 0;
  for (int k = 0; k < stages; ++k) {
    sol.starts_.push_back(t);
    t += lengths[k];
  }
  std::vector<double> upper(n);
  std::vector<SequenceCode> greedy(n);
  for (int k = stages - 1; k >= 0; --k) {
    const int l = lengths[k];
    const StageRows rows = RowsOf(automaton, sol.starts_[k], l);
    const double* v_next = &sol.values_[(k + 1) * n];
    double* value = &sol.values_[k * n];
    SequenceCode* choice = &sol.choice_[k * n];
    StageBounds bounds;
    if (absl::Status s =
            SolveUnconstrained(rows, sol.num_states_, v_next, upper.data(),
                               greedy.data(), budget, &bounds);
        !s.ok()) {
      return s;
    }
    const double beta = sol.betas_[k];
    const CompletionBound& bound = *bound_of[l];
    BudgetTicker ticker(budget);
    SoftScan scan(rows, bounds, bound, *bdm, beta, n, &ticker);
    Symbol symbols[StageClasses::kMaxLength];
    for (size_t s = 0; s < n; ++s) {
      for (int d = 0; d < l; ++d) {
        symbols[d] = static_cast<Symbol>(CodeSymbol(greedy[s], l, d));
      }
      const double incumbent =
          upper[s] -
          beta * estimator->EstimateUnchecked(absl::MakeConstSpan(symbols, l));
      if (!scan.Run(static_cast<StateId>(s), incumbent, greedy[s], &value[s],
                    &choice[s])) {
        break;
      }
    }
    if (absl::Status s = CheckBudget(budget); !s.ok()) return s;
  }
  return sol;
}

absl::StatusOr<ScapPlan> ScapSolution::Extract(const Automaton& automaton,
                                               const BdmEstimator& estimator,
                                               StateId start) const {
  if (absl::Status s = automaton.CheckStart(start, "start"); !s.ok()) return s;
  if (std::isinf(Value(0, start))) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "no admissible sequence from state %d: some stage admits none", start));
  }
  ScapPlan plan;
  StateId s = start;
  plan.states.push_back(s);
  Symbol symbols[StageClasses::kMaxLength];
  for (int k = 0; k < num_stages(); ++k) {
    const SequenceCode code = Choice(k, s);
    const int l = lengths_[k];
    for (int d = 0; d < l; ++d) {
      const int a = CodeSymbol(code, l, d);
      const int t = starts_[k] + d;
      plan.actions.push_back(a);
      plan.reward += automaton.Reward(t, s, a);
      s = automaton.Next(t, s, a);
      plan.states.push_back(s);
      symbols[d] = static_cast<Symbol>(a);
    }
    const double c =
        estimator.EstimateUnchecked(absl::MakeConstSpan(symbols, l));
    plan.stage_complexity.push_back(c);
    plan.objective -= betas_[k] * c;
  }
  plan.objective += plan.reward;
  return plan;
}

}  // namespace kplan
