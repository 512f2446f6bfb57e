#include "tools/maps/map_generators.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace kplan::mapgen {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;

// SplitMix64 (Steele, Lea, Flood 2014): a fixed, portable stream.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n). REQUIRES: n >= 1.
  uint64_t Uniform(uint64_t n) {
    const uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    for (;;) {
      const uint64_t r = Next();
      if (r >= threshold) return r % n;
    }
  }
  // Uniform in [0, 1) with 53 bits.
  double Unit() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  uint64_t state_;
};

// A blocked/free raster, 0-based, row-major; converted to a GridMap at the
// end.
struct Raster {
  int width;
  int height;
  std::vector<uint8_t> blocked;
  Raster(int w, int h, bool fill)
      : width(w), height(h), blocked(static_cast<size_t>(w) * h, fill) {}
  void Set(int x, int y, bool b) {
    blocked[static_cast<size_t>(y) * width + x] = b;
  }
  GridMap ToMap() const {
    GridMap map;
    map.width = width;
    map.height = height;
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        if (blocked[static_cast<size_t>(y) * width + x]) {
          map.obstacles.push_back(Cell{x + 1, y + 1});
        }
      }
    }
    return map;
  }
};

absl::StatusOr<GridMap> Maze(const MapOptions& o) {
  const int c = o.corridor_width;
  const int step = c + 1;
  const int nx = (o.width - 1) / step;
  const int ny = (o.height - 1) / step;
  if (nx < 1 || ny < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "a maze with corridor_width %d needs width and height >= %d, got "
        "%dx%d",
        c, c + 2, o.width, o.height));
  }
  Raster r(o.width, o.height, true);
  auto carve = [&](int x0, int y0, int w, int h) {
    for (int y = y0; y < y0 + h; ++y) {
      for (int x = x0; x < x0 + w; ++x) r.Set(x, y, false);
    }
  };
  Rng rng(o.seed);
  std::vector<uint8_t> visited(static_cast<size_t>(nx) * ny, 0);
  std::vector<std::pair<int, int>> stack = {{0, 0}};
  visited[0] = 1;
  carve(1, 1, c, c);
  static constexpr int kDx[4] = {1, 0, -1, 0};
  static constexpr int kDy[4] = {0, 1, 0, -1};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    int options[4];
    int n = 0;
    for (int d = 0; d < 4; ++d) {
      const int ni = i + kDx[d], nj = j + kDy[d];
      if (ni < 0 || nj < 0 || ni >= nx || nj >= ny) continue;
      if (visited[static_cast<size_t>(nj) * nx + ni]) continue;
      options[n++] = d;
    }
    if (n == 0) {
      stack.pop_back();
      continue;
    }
    const int d = options[rng.Uniform(n)];
    const int ni = i + kDx[d], nj = j + kDy[d];
    visited[static_cast<size_t>(nj) * nx + ni] = 1;
    // The cell and the wall between the two cells.
    carve(1 + ni * step, 1 + nj * step, c, c);
    const int x0 = 1 + std::min(i, ni) * step, y0 = 1 + std::min(j, nj) * step;
    if (kDx[d] != 0) {
      carve(x0 + c, y0, 1, c);
    } else {
      carve(x0, y0 + c, c, 1);
    }
    stack.push_back({ni, nj});
  }
  return r.ToMap();
}

absl::StatusOr<GridMap> Rooms(const MapOptions& o) {
  const int step = o.room_size + 1;
  const int nx = std::max(1, (o.width - 1) / step);
  const int ny = std::max(1, (o.height - 1) / step);
  if (o.width < 3 || o.height < 3) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "rooms need width and height >= 3, got %dx%d", o.width, o.height));
  }
  // Walls at wx[k] = k * (width - 1) / nx: rooms as equal as possible.
  std::vector<int> wx(nx + 1), wy(ny + 1);
  for (int k = 0; k <= nx; ++k) wx[k] = k * (o.width - 1) / nx;
  for (int k = 0; k <= ny; ++k) wy[k] = k * (o.height - 1) / ny;
  Raster r(o.width, o.height, false);
  for (int x : wx) {
    for (int y = 0; y < o.height; ++y) r.Set(x, y, true);
  }
  for (int y : wy) {
    for (int x = 0; x < o.width; ++x) r.Set(x, y, true);
  }
  Rng rng(o.seed);
  // One or two doors in the wall segment [lo, hi] (inclusive) of a line.
  auto doors = [&](int lo, int hi, auto open) {
    const int len = hi - lo + 1;
    if (len < 1) return;
    const int count = 1 + static_cast<int>(rng.Uniform(2));
    for (int k = 0; k < count; ++k)
      open(lo + static_cast<int>(rng.Uniform(len)));
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx) {  // wall to the right of room (i, j)
        const int x = wx[i + 1];
        doors(wy[j] + 1, wy[j + 1] - 1, [&](int y) { r.Set(x, y, false); });
      }
      if (j + 1 < ny) {  // wall below room (i, j)
        const int y = wy[j + 1];
        doors(wx[i] + 1, wx[i + 1] - 1, [&](int x) { r.Set(x, y, false); });
      }
    }
  }
  return r.ToMap();
}

GridMap Random(const MapOptions& o) {
  Raster r(o.width, o.height, false);
  Rng rng(o.seed);
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      r.Set(x, y, rng.Unit() < o.obstacle_probability);
    }
  }
  std::vector<Cell> keep = o.keep_free;
  if (keep.empty()) keep = {Cell{1, 1}, Cell{o.width, o.height}};
  const int k = o.keep_free_radius;
  for (const Cell& c : keep) {
    for (int y = std::max(1, c.y - k); y <= std::min(o.height, c.y + k); ++y) {
      for (int x = std::max(1, c.x - k); x <= std::min(o.width, c.x + k); ++x) {
        r.Set(x - 1, y - 1, false);
      }
    }
  }
  return r.ToMap();
}

GridMap Open(const MapOptions& o) {
  Raster r(o.width, o.height, false);
  if (o.border) {
    for (int x = 0; x < o.width; ++x) {
      r.Set(x, 0, true);
      r.Set(x, o.height - 1, true);
    }
    for (int y = 0; y < o.height; ++y) {
      r.Set(0, y, true);
      r.Set(o.width - 1, y, true);
    }
  }
  return r.ToMap();
}

size_t Index(const GridMap& map, Cell c) {
  return static_cast<size_t>(c.y - 1) * map.width + (c.x - 1);
}

}  // namespace

absl::StatusOr<MapKind> ParseMapKind(absl::string_view name) {
  if (name == "maze") return MapKind::kMaze;
  if (name == "rooms") return MapKind::kRooms;
  if (name == "random") return MapKind::kRandom;
  if (name == "open") return MapKind::kOpen;
  return absl::InvalidArgumentError(absl::StrCat(
      "map kind must be maze, rooms, random or open, got \"", name, "\""));
}

absl::string_view MapKindName(MapKind kind) {
  switch (kind) {
    case MapKind::kMaze:
      return "maze";
    case MapKind::kRooms:
      return "rooms";
    case MapKind::kRandom:
      return "random";
    case MapKind::kOpen:
      return "open";
  }
  return "unknown";
}

absl::StatusOr<GridMap> GenerateMap(const MapOptions& o) {
  if (o.width < 1 || o.height < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "width and height must be >= 1, got %dx%d", o.width, o.height));
  }
  if (int64_t{o.width} * o.height > kMaxGeneratedCells) {
    return absl::InvalidArgumentError(
        absl::StrFormat("width * height must be <= %d, got %dx%d",
                        kMaxGeneratedCells, o.width, o.height));
  }
  switch (o.kind) {
    case MapKind::kMaze:
      if (o.corridor_width < 1) {
        return absl::InvalidArgumentError(absl::StrCat(
            "corridor_width must be >= 1, got ", o.corridor_width));
      }
      return Maze(o);
    case MapKind::kRooms:
      if (o.room_size < 1) {
        return absl::InvalidArgumentError(
            absl::StrCat("room_size must be >= 1, got ", o.room_size));
      }
      return Rooms(o);
    case MapKind::kRandom:
      if (!(o.obstacle_probability >= 0 && o.obstacle_probability <= 1)) {
        return absl::InvalidArgumentError(
            absl::StrCat("obstacle_probability must be in [0, 1], got ",
                         o.obstacle_probability));
      }
      if (o.keep_free_radius < 0) {
        return absl::InvalidArgumentError(absl::StrCat(
            "keep_free_radius must be >= 0, got ", o.keep_free_radius));
      }
      for (const Cell& c : o.keep_free) {
        if (c.x < 1 || c.y < 1 || c.x > o.width || c.y > o.height) {
          return absl::InvalidArgumentError(
              absl::StrFormat("keep_free cell (%d,%d) is outside the %dx%d map",
                              c.x, c.y, o.width, o.height));
        }
      }
      return Random(o);
    case MapKind::kOpen:
      return Open(o);
  }
  return absl::InvalidArgumentError("unknown map kind");
}

std::vector<bool> FreeCells(const GridMap& map) {
  std::vector<bool> free(static_cast<size_t>(map.width) * map.height, true);
  for (const Cell& c : map.obstacles) free[Index(map, c)] = false;
  return free;
}

namespace {

// The map as a grid world with `actions`, and its blocked cells: the moves
// below follow core's rule (GridMoveTarget), not a copy of it.
GridSpec RoomOf(const GridMap& map, GridActions actions) {
  GridSpec spec;
  spec.width = map.width;
  spec.height = map.height;
  spec.actions = actions;
  spec.obstacles = map.obstacles;
  return spec;
}

std::vector<bool> BlockedOf(const GridMap& map) {
  std::vector<bool> blocked = FreeCells(map);
  blocked.flip();
  return blocked;
}

}  // namespace

std::vector<int32_t> BfsDistances(const GridMap& map, Cell from) {
  const GridSpec room = RoomOf(map, GridActions::kFour);
  const std::vector<bool> blocked = BlockedOf(map);
  const std::vector<GridMove> moves = GridMoves(room.actions);
  std::vector<int32_t> dist(blocked.size(), -1);
  std::vector<uint32_t> queue;
  queue.reserve(blocked.size());
  const size_t s = Index(map, from);
  dist[s] = 0;
  queue.push_back(static_cast<uint32_t>(s));
  for (size_t head = 0; head < queue.size(); ++head) {
    const uint32_t u = queue[head];
    const Cell c = GridCell(room, u);
    for (const GridMove& move : moves) {
      const Cell to = GridMoveTarget(room, blocked, c, move);
      const size_t v = Index(map, to);
      if (dist[v] >= 0) continue;  // the start, a wall (to == c) or seen
      dist[v] = dist[u] + 1;
      queue.push_back(static_cast<uint32_t>(v));
    }
  }
  return dist;
}

double OctileDistance(const GridMap& map, Cell from, Cell to) {
  const GridSpec room = RoomOf(map, GridActions::kEight);
  const std::vector<bool> blocked = BlockedOf(map);
  const std::vector<GridMove> moves = GridMoves(room.actions);
  // Costs as (straight, diagonal) move counts, so that every path's length
  // is computed the same way (s + d * sqrt 2) whatever the order.
  struct Cost {
    int32_t straight = -1;
    int32_t diagonal = 0;
    double value() const { return straight + diagonal * kSqrt2; }
  };
  std::vector<Cost> cost(blocked.size());
  std::vector<uint8_t> closed(blocked.size(), 0);
  auto heuristic = [&](Cell c) {
    const int dx = std::abs(c.x - to.x), dy = std::abs(c.y - to.y);
    return std::max(dx, dy) + (kSqrt2 - 1) * std::min(dx, dy);
  };
  using Entry = std::pair<double, uint32_t>;  // f, cell
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const size_t s = Index(map, from), g = Index(map, to);
  cost[s] = Cost{0, 0};
  open.push({heuristic(from), static_cast<uint32_t>(s)});
  while (!open.empty()) {
    const uint32_t u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == g) return cost[u].value();
    const Cell c = GridCell(room, u);
    for (const GridMove& move : moves) {
      const Cell next = GridMoveTarget(room, blocked, c, move);
      const size_t v = Index(map, next);
      if (closed[v]) continue;  // also a blocked move (next == c)
      Cost n = cost[u];
      (move.dx != 0 && move.dy != 0 ? n.diagonal : n.straight) += 1;
      if (cost[v].straight < 0 || n.value() < cost[v].value()) {
        cost[v] = n;
        open.push({n.value() + heuristic(next), static_cast<uint32_t>(v)});
      }
    }
  }
  return -1;
}

std::vector<MapProblem> RandomProblems(const GridMap& map, int count,
                                       uint64_t seed) {
  const std::vector<bool> free = FreeCells(map);
  const int w = map.width;
  // Connected components (4-connected; the same sets as 8-connected without
  // corner cutting).
  const int h = map.height;
  std::vector<int32_t> component(free.size(), -1);
  std::vector<std::vector<uint32_t>> members;
  for (size_t i = 0; i < free.size(); ++i) {
    if (!free[i] || component[i] >= 0) continue;
    const int id = static_cast<int>(members.size());
    std::vector<uint32_t>& cells = members.emplace_back();
    component[i] = id;
    cells.push_back(static_cast<uint32_t>(i));
    for (size_t head = 0; head < cells.size(); ++head) {
      const uint32_t u = cells[head];
      const int x = static_cast<int>(u % w), y = static_cast<int>(u / w);
      auto visit = [&](int nx, int ny) {
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) return;
        const size_t v = static_cast<size_t>(ny) * w + nx;
        if (!free[v] || component[v] >= 0) return;
        component[v] = id;
        cells.push_back(static_cast<uint32_t>(v));
      };
      visit(x + 1, y);
      visit(x, y + 1);
      visit(x - 1, y);
      visit(x, y - 1);
    }
  }
  // Starts: the free cells of components with at least two cells.
  std::vector<uint32_t> starts;
  for (size_t i = 0; i < free.size(); ++i) {
    if (free[i] && members[component[i]].size() >= 2) {
      starts.push_back(static_cast<uint32_t>(i));
    }
  }
  std::vector<MapProblem> problems;
  if (starts.empty()) return problems;
  Rng rng(seed);
  for (int k = 0; k < count; ++k) {
    const uint32_t s = starts[rng.Uniform(starts.size())];
    const std::vector<uint32_t>& same = members[component[s]];
    uint32_t g = s;
    while (g == s) g = same[rng.Uniform(same.size())];
    MapProblem p;
    p.start = Cell{static_cast<int>(s % w) + 1, static_cast<int>(s / w) + 1};
    p.goal = Cell{static_cast<int>(g % w) + 1, static_cast<int>(g / w) + 1};
    p.moves = BfsDistances(map, p.start)[g];
    p.octile = OctileDistance(map, p.start, p.goal);
    p.bucket = static_cast<int>(std::floor(p.octile / 4));
    problems.push_back(p);
  }
  std::stable_sort(problems.begin(), problems.end(),
                   [](const MapProblem& a, const MapProblem& b) {
                     return a.bucket < b.bucket;
                   });
  return problems;
}

std::string FormatScenarios(const GridMap& map, absl::string_view map_name,
                            const std::vector<MapProblem>& problems) {
  std::string out = "version 1\n";
  for (const MapProblem& p : problems) {
    absl::StrAppendFormat(&out, "%d\t%s\t%d\t%d\t%d\t%d\t%d\t%d\t%.8f\n",
                          p.bucket, map_name, map.width, map.height,
                          p.start.x - 1, p.start.y - 1, p.goal.x - 1,
                          p.goal.y - 1, p.octile);
  }
  return out;
}

absl::StatusOr<MapProblem> ProblemAtDistance(const GridMap& map, int moves,
                                             uint64_t seed) {
  const std::vector<bool> free = FreeCells(map);
  const int w = map.width;
  size_t s = 0;
  while (s < free.size() && !free[s]) ++s;
  if (s == free.size()) return absl::NotFoundError("the map has no free cell");
  const Cell start{static_cast<int>(s % w) + 1, static_cast<int>(s / w) + 1};
  const std::vector<int32_t> dist = BfsDistances(map, start);
  int best = 0;
  for (int32_t d : dist) {
    if (d <= moves) best = std::max(best, static_cast<int>(d));
  }
  if (best == 0) {
    return absl::NotFoundError(absl::StrFormat(
        "no cell is reachable from the start (%d,%d)", start.x, start.y));
  }
  std::vector<uint32_t> candidates;
  for (size_t i = 0; i < dist.size(); ++i) {
    if (dist[i] == best) candidates.push_back(static_cast<uint32_t>(i));
  }
  Rng rng(seed);
  const uint32_t g = candidates[rng.Uniform(candidates.size())];
  MapProblem p;
  p.start = start;
  p.goal = Cell{static_cast<int>(g % w) + 1, static_cast<int>(g / w) + 1};
  p.moves = best;
  p.octile = OctileDistance(map, p.start, p.goal);
  p.bucket = static_cast<int>(std::floor(p.octile / 4));
  return p;
}

}  // namespace kplan::mapgen
