// Deterministic map generators for MovingAI-format grid maps (benchmarks,
// tests, kplan-mapgen), and random start/goal problems on them.
//
// Every generator is a pure function of its arguments: the same kind, size,
// options and seed give the same GridMap on every platform (the random
// numbers come from a SplitMix64 stream of our own, not from <random>'s
// implementation-defined distributions). Maps use kplan's 1-based cells.
//
//   maze    a perfect maze (recursive backtracker on a lattice of square
//           cells `corridor_width` wide, walls 1 cell thick): with width 1
//           there is exactly one simple path between two free cells
//   rooms   a lattice of square rooms `room_size` wide separated by walls 1
//           cell thick, each inner wall with one or two doors (1 cell wide)
//   random  each cell blocked with probability `obstacle_probability`,
//           except the squares of radius `keep_free_radius` (Chebyshev)
//           around the `keep_free` cells (default: the two corners (1,1)
//           and (width,height))
//   open    no obstacles, or only a 1-cell border when `border` is set
//
// Plain functions; thread-compatible.
#ifndef KPLAN_TOOLS_MAPS_MAP_GENERATORS_H_
#define KPLAN_TOOLS_MAPS_MAP_GENERATORS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/automaton/grid_world.h"
#include "core/maps/movingai.h"

namespace kplan::mapgen {

enum class MapKind { kMaze, kRooms, kRandom, kOpen };

// "maze", "rooms", "random", "open".
absl::StatusOr<MapKind> ParseMapKind(absl::string_view name);
absl::string_view MapKindName(MapKind kind);

struct MapOptions {
  MapKind kind = MapKind::kMaze;
  int width = 64;
  int height = 64;
  uint64_t seed = 1;
  int corridor_width = 1;             // maze: >= 1
  int room_size = 15;                 // rooms: interior side, >= 1
  double obstacle_probability = 0.2;  // random: in [0, 1]
  std::vector<Cell> keep_free;        // random: empty = the two corners
  int keep_free_radius = 2;           // random: >= 0
  bool border = false;                // open
};

// Largest width * height a generator accepts (the size MovingAI's largest
// maps have, 4096 x 4096).
inline constexpr int64_t kMaxGeneratedCells = int64_t{1} << 24;

// INVALID_ARGUMENT naming the option and value for a width or height < 1 or
// a size above kMaxGeneratedCells, an option out of range, or a keep_free
// cell outside the map.
absl::StatusOr<GridMap> GenerateMap(const MapOptions& options);

// A row-major passability grid: free[(y - 1) * width + (x - 1)].
std::vector<bool> FreeCells(const GridMap& map);

// 4-connected breadth-first distances (moves) from `from` to every cell, -1
// where unreachable or blocked. REQUIRES: `from` is a free cell of the map.
std::vector<int32_t> BfsDistances(const GridMap& map, Cell from);

// Octile distance from `from` to `to` with 8-connected moves that never cut
// a corner (a diagonal needs both orthogonal neighbours free), the length
// MovingAI's .scen files give: straight moves cost 1, diagonals sqrt(2).
// -1 if `to` is unreachable. REQUIRES: both are free cells of the map.
double OctileDistance(const GridMap& map, Cell from, Cell to);

// One start/goal problem (1-based cells).
struct MapProblem {
  Cell start;
  Cell goal;
  int moves = 0;      // 4-connected BFS moves
  double octile = 0;  // OctileDistance
  int bucket = 0;     // floor(octile / 4), as MovingAI buckets
};

// `count` problems with start != goal, both free and connected to each other,
// drawn from `seed`; sorted by bucket (then by draw order). Fewer (possibly
// none) if the map has no two connected free cells. Deterministic.
std::vector<MapProblem> RandomProblems(const GridMap& map, int count,
                                       uint64_t seed);

// The problems as a MovingAI .scen file: "version 1", then per problem
// bucket, map name, width, height, start x, start y, goal x, goal y (0-based)
// and the octile length with 8 decimals, tab-separated.
std::string FormatScenarios(const GridMap& map, absl::string_view map_name,
                            const std::vector<MapProblem>& problems);

// A start/goal pair for benchmarks: start is the free cell nearest (1,1) in
// row-major order, the goal a seeded choice among the cells whose BFS
// distance from it is exactly `moves`, or, when there is none, among those at
// the largest distance below `moves`. NOT_FOUND if no cell but the start is
// reachable.
absl::StatusOr<MapProblem> ProblemAtDistance(const GridMap& map, int moves,
                                             uint64_t seed);

}  // namespace kplan::mapgen

#endif  // KPLAN_TOOLS_MAPS_MAP_GENERATORS_H_
