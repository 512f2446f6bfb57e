// Test support: a breadth-first search written independently of
// core/maps, to check the shortest paths the library and the server find.
#ifndef KPLAN_TESTS_SUPPORT_REFERENCE_BFS_H_
#define KPLAN_TESTS_SUPPORT_REFERENCE_BFS_H_

#include <deque>
#include <vector>

#include "core/automaton/automaton.h"

namespace kplan::testing {

// The fewest steps from `start` to a state s with goal[s], over every
// action of the automaton's first table (stay included, which never
// shortens a path), or -1 if none is reachable.
inline int ReferenceMoves(const Automaton& m, StateId start,
                          const std::vector<bool>& goal) {
  std::vector<int> dist(m.num_states(), -1);
  std::deque<StateId> queue = {start};
  dist[start] = 0;
  while (!queue.empty()) {
    const StateId s = queue.front();
    queue.pop_front();
    if (goal[s]) return dist[s];
    for (int a = 0; a < m.num_actions(); ++a) {
      const StateId t = m.Next(0, s, a);
      if (dist[t] < 0) {
        dist[t] = dist[s] + 1;
        queue.push_back(t);
      }
    }
  }
  return -1;
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_REFERENCE_BFS_H_
