// MovingAI benchmark files (Sturtevant 2012, movingai.com/benchmarks):
// grid maps (.map) and start/goal problems (.scen), parsed into kplan's
// grid terms.
//
// A .map file is a header of four lines, "type octile", "height H",
// "width W", "map" (height and width in either order), then H rows of W
// characters. Characters:
//   passable: '.' (ground), 'G' (ground), 'S' (swamp)
//   blocked:  '@' and 'O' (out of bounds), 'T' (trees), 'W' (water)
// kplan has one terrain, so swamp is ground and water is a wall (MovingAI's
// "water is passable only from water" is not modelled). Lines may end in
// "\n" or "\r\n"; empty lines after the last row are ignored.
//
// A .scen file is "version 1" (or "version 1.0", "version 1.00") and then
// one problem per line (empty lines are skipped): bucket, map name, map width,
// map height, start x, start y, goal x, goal y, optimal length, separated by
// tabs or spaces (so a map name has no spaces, as in MovingAI's files).
// Coordinates there are 0-based from the top-left corner, x = column, y = row;
// ParseScenarios converts them to kplan's 1-based cells (x + 1, y + 1).
//
// Every error is INVALID_ARGUMENT naming the line (1-based) and, for a bad
// character, the column (1-based). Plain functions; thread-compatible.
#ifndef KPLAN_CORE_MAPS_MOVINGAI_H_
#define KPLAN_CORE_MAPS_MOVINGAI_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/automaton/grid_world.h"

namespace kplan {

struct GridMap {
  int width = 0;
  int height = 0;
  // Blocked cells, 1-based, in row-major order (y, then x).
  std::vector<Cell> obstacles;
};

// `max_cells` caps width * height, checked from the header before any row
// is read (a larger map is INVALID_ARGUMENT naming both sizes and the cap,
// and `cap_source`, where the cap comes from, when given).
absl::StatusOr<GridMap> ParseMovingAiMap(absl::string_view text,
                                         int64_t max_cells,
                                         absl::string_view cap_source = "");

struct Scenario {
  int line = 0;  // 1-based line in the .scen file
  int bucket = 0;
  std::string map_name;
  int map_width = 0;
  int map_height = 0;
  Cell start;  // 1-based (converted)
  Cell goal;   // 1-based (converted)
  // The file's optimal length (octile: diagonal moves cost sqrt 2), as
  // given; kplan counts moves instead, see core/maps/grid_paths.h.
  double optimal_length = 0;
};

// Coordinates are checked against each line's own map width and height.
absl::StatusOr<std::vector<Scenario>> ParseMovingAiScenarios(
    absl::string_view text);

// The map as a .map file (type octile, '.' and '@'), for tools and tests.
std::string FormatMovingAiMap(const GridMap& map);

}  // namespace kplan

#endif  // KPLAN_CORE_MAPS_MOVINGAI_H_
