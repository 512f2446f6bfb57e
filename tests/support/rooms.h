// Test support: the kplan.v1 automaton the RPC tests ask for most, the
// empty square room of the paper's Evaluation 1.
#ifndef KPLAN_TESTS_SUPPORT_ROOMS_H_
#define KPLAN_TESTS_SUPPORT_ROOMS_H_

#include "kplan/v1/automaton.pb.h"

namespace kplan::testing {

// EVAL1's room of side n (preset GRID_PRESET_EVAL1: start (1,1), goal
// (n,n), horizon 2(n-1)-1), with `actions`.
inline v1::Automaton Room(
    int n, v1::GridActionSet actions = v1::GRID_ACTION_SET_FOUR) {
  v1::Automaton a;
  a.mutable_grid()->set_preset(v1::GRID_PRESET_EVAL1);
  a.mutable_grid()->set_size(n);
  a.mutable_grid()->set_actions(actions);
  return a;
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_ROOMS_H_
