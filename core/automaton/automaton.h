// Automaton: the finite-horizon, time-varying deterministic automaton with
// rewards of the paper, M = <S, A, T, (f_t, r_t)>.
//
// States are 0..num_states-1, actions 0..num_actions-1 (each with a name).
// A run takes the actions a_0..a_T, i.e. T+1 steps: s_{t+1} = f_t(s_t, a_t)
// and the reward r_t(s_t, a_t) is earned at step t. The transition and reward
// functions are either one stationary table (used for every t) or one table
// per t = 0..T. Tables are row-major: entry [s * num_actions + a].
//
// Automaton is immutable after Create(); safe to share across threads.
#ifndef KPLAN_CORE_AUTOMATON_AUTOMATON_H_
#define KPLAN_CORE_AUTOMATON_AUTOMATON_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace kplan {

using StateId = uint32_t;
using ActionId = uint32_t;

// Everything an automaton is made of; validated by Automaton::Create().
struct AutomatonSpec {
  int num_states = 0;
  std::vector<std::string> action_names;  // one per action
  int horizon = 0;                        // T: actions a_0..a_T
  int start_state = 0;                    // default start for searches
  // One layer (stationary) or horizon + 1 layers (one per t), each of
  // num_states * num_actions entries.
  std::vector<std::vector<int64_t>> next;
  std::vector<std::vector<double>> reward;
};

class Automaton {
 public:
  // Largest |S|, and largest number of table entries an automaton may store:
  // |S| * |A| * layers, with 1 layer if stationary and T + 1 otherwise (a
  // stationary automaton's horizon costs no table memory; the per-step
  // memory of DpSolution::Solve() is charged to its WorkBudget instead).
  static constexpr int64_t kMaxStates = int64_t{1} << 28;
  static constexpr int64_t kMaxSize = int64_t{1} << 30;
  static constexpr int kMaxActions = 64;
  // Longest action name, in bytes: names are labels (the grid's are at most
  // 10 bytes) echoed in every solution, not payloads.
  static constexpr int kMaxActionNameBytes = 64;

  // INVALID_ARGUMENT naming the field and the value for: num_states < 1 or
  // > kMaxStates; no actions or more than kMaxActions; an empty, duplicate
  // or longer than kMaxActionNameBytes action name (quoted, see
  // core/util/quote.h); horizon < 0; start_state out of range; a layer count
  // other than 1 or horizon + 1; a layer of the wrong size; a next state out of
  // range; a non-finite reward, or rewards whose largest total over the
  // horizon overflows a double; |S| * |A| * layers > kMaxSize (checked
  // before any layer is read).
  static absl::StatusOr<Automaton> Create(AutomatonSpec spec);

  int num_states() const { return num_states_; }
  int num_actions() const { return num_actions_; }
  int horizon() const { return horizon_; }
  // Number of steps T + 1.
  int steps() const { return horizon_ + 1; }
  StateId start_state() const { return start_state_; }
  const std::vector<std::string>& action_names() const { return action_names_; }
  bool stationary() const { return next_.size() == 1; }
  // Sum over the steps of each step's largest |reward|: bounds |R| of every
  // run and every value the DP forms (finite by Create()'s rule).
  double reward_bound() const { return reward_bound_; }

  // REQUIRES: 0 <= t <= horizon(), s < num_states(), a < num_actions().
  StateId Next(int t, StateId s, ActionId a) const {
    return next_[stationary() ? 0 : t][s * num_actions_ + a];
  }
  double Reward(int t, StateId s, ActionId a) const {
    return reward_[stationary() ? 0 : t][s * num_actions_ + a];
  }
  // Rows of layer t (num_actions() entries from s * num_actions()).
  const StateId* NextRow(int t) const {
    return next_[stationary() ? 0 : t].data();
  }
  const double* RewardRow(int t) const {
    return reward_[stationary() ? 0 : t].data();
  }

  // Runs `actions` (of any length <= steps()) from `start`; fills the visited
  // states s_0..s_n (n + 1 of them) if `states` is non-null and returns the
  // total reward. INVALID_ARGUMENT on a bad start, action or length.
  absl::StatusOr<double> Run(StateId start, const std::vector<int>& actions,
                             std::vector<StateId>* states = nullptr) const;

  // Checks a start state given by a caller: INVALID_ARGUMENT naming `field`.
  absl::Status CheckStart(int64_t start, const char* field) const;

 private:
  Automaton() = default;

  int num_states_ = 0;
  int num_actions_ = 0;
  int horizon_ = 0;
  StateId start_state_ = 0;
  std::vector<std::string> action_names_;
  std::vector<std::vector<StateId>> next_;
  std::vector<std::vector<double>> reward_;
  double reward_bound_ = 0;
};

}  // namespace kplan

#endif  // KPLAN_CORE_AUTOMATON_AUTOMATON_H_
