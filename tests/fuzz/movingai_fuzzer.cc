// Fuzzes the MovingAI parsers (core/maps/movingai.h) and the grid shortest
// paths (core/maps/grid_paths.h).
//
// The first byte picks the input: a .map text, a .scen text, or a small map
// built from bits and written with FormatMovingAiMap. Parsing must never
// crash; a refused text is INVALID_ARGUMENT with a "map line L" / "scen
// line L" message, an accepted one has cells in range and formats back to
// a map that parses to the same cells. For every small parsed map with a
// start and a goal on free cells: ShortestPathMoves() equals the length of
// BfsPathActions() and an independent breadth-first search over
// MakeGridWorld()'s transition table, and the BFS actions, run through that
// automaton, move at every step and end on the goal.
#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "core/automaton/grid_world.h"
#include "core/maps/grid_paths.h"
#include "core/maps/movingai.h"
#include "fuzz/fuzz_input.h"
#include "support/reference_bfs.h"

namespace kplan::fuzz {
namespace {

// Maps up to this many cells are parsed; the path checks run on them all.
constexpr int64_t kMaxCells = 4096;

constexpr GridActions kActions[] = {GridActions::kFour, GridActions::kFive,
                                    GridActions::kEight, GridActions::kNine};

void CheckPaths(const GridMap& map, FuzzInput& in) {
  std::vector<bool> blocked(static_cast<size_t>(map.width) * map.height);
  for (Cell c : map.obstacles) {
    blocked[static_cast<size_t>(c.y - 1) * map.width + (c.x - 1)] = true;
  }
  std::vector<Cell> free;
  for (int y = 1; y <= map.height; ++y) {
    for (int x = 1; x <= map.width; ++x) {
      if (!blocked[static_cast<size_t>(y - 1) * map.width + (x - 1)]) {
        free.push_back({x, y});
      }
    }
  }
  if (free.empty()) return;
  GridSpec spec;
  spec.width = map.width;
  spec.height = map.height;
  spec.obstacles = map.obstacles;
  spec.actions = kActions[in.Byte() % 4];
  const int n = static_cast<int>(free.size());
  spec.start = free[in.Range(0, n - 1)];
  spec.goals = {free[in.Range(0, n - 1)]};
  spec.horizon = 0;

  absl::StatusOr<int> d = ShortestPathMoves(spec);
  absl::StatusOr<std::vector<int>> path = BfsPathActions(spec);
  absl::StatusOr<Automaton> world = MakeGridWorld(spec);
  FUZZ_CHECK_OK(world);
  const StateId start = GridState(spec, spec.start);
  const StateId goal = GridState(spec, spec.goals[0]);
  std::vector<bool> is_goal(world->num_states(), false);
  is_goal[goal] = true;
  const int expected = testing::ReferenceMoves(*world, start, is_goal);
  if (expected < 0) {
    FUZZ_CHECK(!d.ok() && !path.ok());
    FUZZ_CHECK(d.status().code() == absl::StatusCode::kInvalidArgument);
    FUZZ_CHECK(absl::StartsWith(d.status().message(), "no path from start"));
    FUZZ_CHECK(path.status() == d.status());
    return;
  }
  FUZZ_CHECK_OK(d);
  FUZZ_CHECK_OK(path);
  FUZZ_CHECK(*d == expected);
  FUZZ_CHECK(static_cast<int>(path->size()) == *d);

  // The BFS actions through the automaton: T = d - 1, so they fill it.
  spec.horizon = *d > 0 ? *d - 1 : 0;
  world = MakeGridWorld(spec);
  FUZZ_CHECK_OK(world);
  std::vector<StateId> states;
  absl::StatusOr<double> reward = world->Run(start, *path, &states);
  FUZZ_CHECK_OK(reward);
  FUZZ_CHECK(states.back() == goal);
  for (size_t t = 0; t + 1 < states.size(); ++t) {
    FUZZ_CHECK(states[t] != states[t + 1]);  // never a stay or a bump
    FUZZ_CHECK(states[t] != goal);           // the goal only at the end
  }
  FUZZ_CHECK(*reward == (*d > 0 ? 1.0 : 0.0));
  const int turns = CountTurns(*path);
  FUZZ_CHECK(turns >= 0 && turns <= (*d > 0 ? *d - 1 : 0));
}

void CheckMap(const absl::StatusOr<GridMap>& map, FuzzInput& in) {
  if (!map.ok()) {
    FUZZ_CHECK(map.status().code() == absl::StatusCode::kInvalidArgument);
    FUZZ_CHECK(absl::StartsWith(map.status().message(), "map line "));
    return;
  }
  FUZZ_CHECK(map->width >= 1 && map->height >= 1);
  FUZZ_CHECK(int64_t{map->width} * map->height <= kMaxCells);
  for (size_t i = 0; i < map->obstacles.size(); ++i) {
    const Cell c = map->obstacles[i];
    FUZZ_CHECK(c.x >= 1 && c.x <= map->width && c.y >= 1 && c.y <= map->height);
    if (i > 0) {  // row-major, no repeats
      const Cell p = map->obstacles[i - 1];
      FUZZ_CHECK(p.y < c.y || (p.y == c.y && p.x < c.x));
    }
  }
  absl::StatusOr<GridMap> again =
      ParseMovingAiMap(FormatMovingAiMap(*map), kMaxCells);
  FUZZ_CHECK_OK(again);
  FUZZ_CHECK(again->width == map->width && again->height == map->height);
  FUZZ_CHECK(again->obstacles == map->obstacles);
  CheckPaths(*map, in);
}

void FuzzOne(FuzzInput& in) {
  const uint8_t kind = in.Byte() % 3;
  if (kind == 0) {
    // A .map text: the path choices come first, the text is the rest.
    const uint8_t choices[3] = {in.Byte(), in.Byte(), in.Byte()};
    const absl::StatusOr<GridMap> map = ParseMovingAiMap(in.Rest(), kMaxCells);
    FuzzInput path_in(choices, sizeof(choices));
    CheckMap(map, path_in);
  } else if (kind == 1) {
    const absl::StatusOr<std::vector<Scenario>> scen =
        ParseMovingAiScenarios(in.Rest());
    if (!scen.ok()) {
      FUZZ_CHECK(scen.status().code() == absl::StatusCode::kInvalidArgument);
      FUZZ_CHECK(absl::StartsWith(scen.status().message(), "scen line "));
      return;
    }
    int last_line = 1;
    for (const Scenario& s : *scen) {
      FUZZ_CHECK(s.line > last_line);
      last_line = s.line;
      FUZZ_CHECK(s.map_width >= 1 && s.map_height >= 1);
      for (Cell c : {s.start, s.goal}) {
        FUZZ_CHECK(c.x >= 1 && c.x <= s.map_width && c.y >= 1 &&
                   c.y <= s.map_height);
      }
      FUZZ_CHECK(s.optimal_length >= 0);
    }
  } else {
    // A map from bits: every cell blocked with probability density / 8.
    GridMap map;
    map.width = in.Range(1, 24);
    map.height = in.Range(1, 24);
    const int density = in.Byte() % 8;
    for (int y = 1; y <= map.height; ++y) {
      for (int x = 1; x <= map.width; ++x) {
        if (in.Byte() % 8 < density) map.obstacles.push_back({x, y});
      }
    }
    const absl::StatusOr<GridMap> parsed =
        ParseMovingAiMap(FormatMovingAiMap(map), kMaxCells);
    FUZZ_CHECK_OK(parsed);
    FUZZ_CHECK(parsed->obstacles == map.obstacles);
    CheckMap(parsed, in);
  }
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(FuzzOne)
