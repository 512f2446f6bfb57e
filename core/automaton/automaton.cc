#include "core/automaton/automaton.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_format.h"
#include "core/util/quote.h"

namespace kplan {

absl::StatusOr<Automaton> Automaton::Create(AutomatonSpec spec) {
  if (spec.num_states < 1 || spec.num_states > kMaxStates) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_states must be in 1..%d, got %d", kMaxStates, spec.num_states));
  }
  const int64_t num_actions = static_cast<int64_t>(spec.action_names.size());
  if (num_actions < 1 || num_actions > kMaxActions) {
    return absl::InvalidArgumentError(
        absl::StrFormat("action_names must have 1..%d entries, got %d",
                        kMaxActions, num_actions));
  }
  absl::flat_hash_set<std::string> names;
  for (int64_t a = 0; a < num_actions; ++a) {
    const std::string& name = spec.action_names[a];
    if (name.empty()) {
      return absl::InvalidArgumentError(
          absl::StrFormat("action_names[%d] must not be empty", a));
    }
    if (name.size() > kMaxActionNameBytes) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "action_names[%d] must be at most %d bytes long, got %d bytes: %s", a,
          kMaxActionNameBytes, name.size(), Quote(name)));
    }
    if (!names.insert(name).second) {
      return absl::InvalidArgumentError(
          absl::StrFormat("action_names[%d] duplicates an earlier name, got %s",
                          a, Quote(name)));
    }
  }
  if (spec.horizon < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("horizon must be >= 0, got %d", spec.horizon));
  }
  const int64_t steps = int64_t{spec.horizon} + 1;
  const int64_t row = int64_t{spec.num_states} * num_actions;
  const int64_t layers = static_cast<int64_t>(spec.next.size());
  if (layers != 1 && layers != steps) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "next must have 1 or horizon + 1 = %d layers, got %d", steps, layers));
  }
  if (static_cast<int64_t>(spec.reward.size()) != layers) {
    return absl::InvalidArgumentError(
        absl::StrFormat("reward must have as many layers as next (%d), got %d",
                        layers, spec.reward.size()));
  }
  // The cap counts what is stored: a stationary automaton keeps one layer
  // however long its horizon. Checked before any layer is read or copied.
  if (row > kMaxSize / layers) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_states * num_actions * layers must be <= %d, got %d * %d * %d",
        kMaxSize, spec.num_states, num_actions, layers));
  }
  if (spec.start_state < 0 || spec.start_state >= spec.num_states) {
    return absl::InvalidArgumentError(
        absl::StrFormat("start_state must be in 0..%d, got %d",
                        spec.num_states - 1, spec.start_state));
  }
  Automaton m;
  m.num_states_ = spec.num_states;
  m.num_actions_ = static_cast<int>(num_actions);
  m.horizon_ = spec.horizon;
  m.start_state_ = static_cast<StateId>(spec.start_state);
  m.next_.resize(layers);
  // Sum over the steps of each step's largest |reward|: it bounds every
  // value the DP forms, so if it is finite no value can overflow to inf
  // (where best - tolerance * |best| would be NaN and Pi empty).
  double reward_bound = 0;
  for (int64_t t = 0; t < layers; ++t) {
    const std::vector<int64_t>& next = spec.next[t];
    const std::vector<double>& reward = spec.reward[t];
    if (static_cast<int64_t>(next.size()) != row) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "next[%d] must have num_states * num_actions = %d entries, got %d", t,
          row, next.size()));
    }
    if (static_cast<int64_t>(reward.size()) != row) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "reward[%d] must have num_states * num_actions = %d entries, got %d",
          t, row, reward.size()));
    }
    m.next_[t].resize(row);
    for (int64_t i = 0; i < row; ++i) {
      if (next[i] < 0 || next[i] >= spec.num_states) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "next[%d][%d] (state %d, action %d) must be in 0..%d, got %d", t, i,
            i / num_actions, i % num_actions, spec.num_states - 1, next[i]));
      }
      if (!std::isfinite(reward[i])) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "reward[%d][%d] (state %d, action %d) must be finite, got %f", t, i,
            i / num_actions, i % num_actions, reward[i]));
      }
      m.next_[t][i] = static_cast<StateId>(next[i]);
    }
    double largest = 0;
    for (double r : reward) largest = std::max(largest, std::fabs(r));
    reward_bound +=
        layers == 1 ? largest * static_cast<double>(spec.horizon + 1) : largest;
  }
  if (!std::isfinite(reward_bound)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "reward: the largest |reward| of each step, summed over the %d steps, "
        "overflows a double; scale the rewards down so every total reward is "
        "finite",
        spec.horizon + 1));
  }
  m.reward_bound_ = reward_bound;
  m.reward_ = std::move(spec.reward);
  m.action_names_ = std::move(spec.action_names);
  return m;
}

absl::Status Automaton::CheckStart(int64_t start, const char* field) const {
  if (start < 0 || start >= num_states_) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s must be in 0..%d, got %d", field, num_states_ - 1, start));
  }
  return absl::OkStatus();
}

absl::StatusOr<double> Automaton::Run(StateId start,
                                      const std::vector<int>& actions,
                                      std::vector<StateId>* states) const {
  if (absl::Status s = CheckStart(start, "start"); !s.ok()) return s;
  if (static_cast<int64_t>(actions.size()) > steps()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("actions must have at most horizon + 1 = %d entries, "
                        "got %d",
                        steps(), actions.size()));
  }
  if (states != nullptr) {
    states->clear();
    states->push_back(start);
  }
  double total = 0;
  StateId s = start;
  for (size_t t = 0; t < actions.size(); ++t) {
    if (actions[t] < 0 || actions[t] >= num_actions_) {
      return absl::InvalidArgumentError(
          absl::StrFormat("actions[%d] must be in 0..%d, got %d", t,
                          num_actions_ - 1, actions[t]));
    }
    total += Reward(static_cast<int>(t), s, actions[t]);
    s = Next(static_cast<int>(t), s, actions[t]);
    if (states != nullptr) states->push_back(s);
  }
  return total;
}

}  // namespace kplan
