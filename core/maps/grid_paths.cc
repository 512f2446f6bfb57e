#include "core/maps/grid_paths.h"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan {

absl::StatusOr<std::vector<int>> BfsPathActions(const GridSpec& spec) {
  absl::StatusOr<std::vector<bool>> blocked = GridBlockedCells(spec);
  if (!blocked.ok()) return blocked.status();
  const int cells = spec.width * spec.height;
  const std::vector<GridMove> moves = GridMoves(spec.actions);
  std::vector<bool> goal(cells, false);
  for (const Cell c : spec.goals) goal[GridState(spec, c)] = true;
  const int start = static_cast<int>(GridState(spec, spec.start));
  std::vector<int> path;
  if (goal[start]) return path;

  // arrival[s]: the action whose move first reached s (so s's parent is s
  // minus that move's step), kUnseen before, kStart for the start. The queue
  // holds cells in discovery order and is expanded first in, first out, so
  // depths never decrease along it and the first goal discovered is a
  // nearest one: the search stops there.
  constexpr int8_t kUnseen = -1;
  constexpr int8_t kStart = -2;
  std::vector<int8_t> arrival(cells, kUnseen);
  std::vector<int32_t> queue;
  queue.reserve(std::min(cells, 1 << 16));
  arrival[start] = kStart;
  queue.push_back(start);
  int found = -1;
  for (size_t head = 0; head < queue.size() && found < 0; ++head) {
    const Cell c = GridCell(spec, queue[head]);
    for (size_t a = 0; a < moves.size(); ++a) {
      if (moves[a].dx == 0 && moves[a].dy == 0) continue;  // stay
      const Cell to = GridMoveTarget(spec, *blocked, c, moves[a]);
      if (to == c) continue;  // wall, obstacle or cut corner
      const int s = static_cast<int>(GridState(spec, to));
      if (arrival[s] != kUnseen) continue;  // keeps its first parent
      arrival[s] = static_cast<int8_t>(a);
      if (goal[s]) {
        found = s;
        break;
      }
      queue.push_back(s);
    }
  }
  if (found < 0) {
    const Cell g = spec.goals[0];
    const bool diagonal = moves.size() >= 8;
    return absl::InvalidArgumentError(
        absl::StrFormat("no path from start (%d,%d) to any goal (e.g. (%d,%d)) "
                        "with %d-connected "
                        "moves%s",
                        spec.start.x, spec.start.y, g.x, g.y, diagonal ? 8 : 4,
                        diagonal ? " (no corner cutting)" : ""));
  }
  // Walk the first parents back to the start.
  for (int s = found; arrival[s] != kStart;) {
    const GridMove& move = moves[arrival[s]];
    path.push_back(arrival[s]);
    const Cell c = GridCell(spec, s);
    s = static_cast<int>(GridState(spec, Cell{c.x - move.dx, c.y - move.dy}));
  }
  std::reverse(path.begin(), path.end());
  return path;
}

absl::StatusOr<int> ShortestPathMoves(const GridSpec& spec) {
  absl::StatusOr<std::vector<int>> path = BfsPathActions(spec);
  if (!path.ok()) return path.status();
  return static_cast<int>(path->size());
}

int CountTurns(const std::vector<int>& actions) {
  int turns = 0;
  for (size_t t = 1; t < actions.size(); ++t) {
    if (actions[t] != actions[t - 1]) ++turns;
  }
  return turns;
}

}  // namespace kplan
