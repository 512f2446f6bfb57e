// tools/maps/map_generators.h: the generators are deterministic for a seed,
// keep the start/goal regions free, and every generated problem is
// reachable (checked with core/maps/grid_paths.h, through the .scen text).
#include "tools/maps/map_generators.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/automaton/grid_world.h"
#include "core/maps/grid_paths.h"
#include "core/maps/movingai.h"

namespace kplan::mapgen {
namespace {

GridMap Make(MapKind kind, int w, int h, uint64_t seed) {
  MapOptions o;
  o.kind = kind;
  o.width = w;
  o.height = h;
  o.seed = seed;
  absl::StatusOr<GridMap> map = GenerateMap(o);
  EXPECT_TRUE(map.ok()) << map.status();
  return map.ok() ? *map : GridMap{};
}

bool SameMap(const GridMap& a, const GridMap& b) {
  return a.width == b.width && a.height == b.height &&
         a.obstacles == b.obstacles;
}

int64_t CountFree(const std::vector<bool>& free) {
  int64_t n = 0;
  for (bool f : free) n += f;
  return n;
}

// Free cells reachable from the first free cell == all free cells.
bool Connected(const GridMap& map) {
  const std::vector<bool> free = FreeCells(map);
  size_t s = 0;
  while (s < free.size() && !free[s]) ++s;
  const std::vector<int32_t> d =
      BfsDistances(map, Cell{static_cast<int>(s % map.width) + 1,
                             static_cast<int>(s / map.width) + 1});
  int64_t reached = 0;
  for (int32_t v : d) reached += v >= 0;
  return reached == CountFree(free);
}

constexpr MapKind kKinds[] = {MapKind::kMaze, MapKind::kRooms, MapKind::kRandom,
                              MapKind::kOpen};

TEST(MapGeneratorsTest, DeterministicForASeed) {
  for (MapKind kind : kKinds) {
    SCOPED_TRACE(std::string(MapKindName(kind)));
    const GridMap a = Make(kind, 67, 41, 7);
    const GridMap b = Make(kind, 67, 41, 7);
    EXPECT_TRUE(SameMap(a, b));
    EXPECT_EQ(FormatMovingAiMap(a), FormatMovingAiMap(b));
    if (kind != MapKind::kOpen) {
      EXPECT_FALSE(SameMap(a, Make(kind, 67, 41, 8)));
    }
  }
}

TEST(MapGeneratorsTest, PinnedMaze) {
  // Guards the portable random stream: seed 1 gives this maze everywhere.
  EXPECT_EQ(FormatMovingAiMap(Make(MapKind::kMaze, 9, 7, 1)),
            "type octile\nheight 7\nwidth 9\nmap\n"
            "@@@@@@@@@\n"
            "@.@...@.@\n"
            "@.@.@.@.@\n"
            "@.@.@.@.@\n"
            "@.@.@.@.@\n"
            "@...@...@\n"
            "@@@@@@@@@\n");
}

TEST(MapGeneratorsTest, MazeIsAPerfectMaze) {
  for (int c : {1, 2, 3}) {
    MapOptions o;
    o.kind = MapKind::kMaze;
    o.width = 64;
    o.height = 48;
    o.seed = 3;
    o.corridor_width = c;
    absl::StatusOr<GridMap> map = GenerateMap(o);
    ASSERT_TRUE(map.ok()) << map.status();
    EXPECT_TRUE(Connected(*map)) << "corridor width " << c;
    if (c == 1) {
      // A tree: edges between free cells = free cells - 1.
      const std::vector<bool> free = FreeCells(*map);
      int64_t edges = 0;
      for (int y = 0; y < map->height; ++y) {
        for (int x = 0; x < map->width; ++x) {
          const size_t i = static_cast<size_t>(y) * map->width + x;
          if (!free[i]) continue;
          if (x + 1 < map->width && free[i + 1]) ++edges;
          if (y + 1 < map->height && free[i + map->width]) ++edges;
        }
      }
      EXPECT_EQ(edges, CountFree(free) - 1);
    }
  }
}

TEST(MapGeneratorsTest, RoomsAreConnected) {
  for (uint64_t seed : {1, 2, 3}) {
    EXPECT_TRUE(Connected(Make(MapKind::kRooms, 100, 70, seed)));
  }
}

TEST(MapGeneratorsTest, RandomKeepsStartAndGoalFree) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    MapOptions o;
    o.kind = MapKind::kRandom;
    o.width = 40;
    o.height = 30;
    o.seed = seed;
    o.obstacle_probability = 0.6;
    absl::StatusOr<GridMap> map = GenerateMap(o);
    ASSERT_TRUE(map.ok());
    const std::vector<bool> free = FreeCells(*map);
    for (int y = 1; y <= 3; ++y) {
      for (int x = 1; x <= 3; ++x) {
        EXPECT_TRUE(free[(y - 1) * 40 + (x - 1)]) << x << "," << y;
        EXPECT_TRUE(free[(30 - y) * 40 + (40 - x)]) << x << "," << y;
      }
    }
    o.keep_free = {Cell{20, 15}};
    o.keep_free_radius = 0;
    map = GenerateMap(o);
    ASSERT_TRUE(map.ok());
    EXPECT_TRUE(FreeCells(*map)[14 * 40 + 19]);
  }
  // About the asked density.
  const GridMap m = Make(MapKind::kRandom, 200, 200, 1);
  const double blocked = m.obstacles.size() / 40000.0;
  EXPECT_NEAR(blocked, 0.2, 0.01);
}

TEST(MapGeneratorsTest, OpenMaps) {
  EXPECT_TRUE(Make(MapKind::kOpen, 10, 5, 1).obstacles.empty());
  MapOptions o;
  o.kind = MapKind::kOpen;
  o.width = 10;
  o.height = 5;
  o.border = true;
  EXPECT_EQ(GenerateMap(o)->obstacles.size(), 2u * 10 + 2u * 3);
}

TEST(MapGeneratorsTest, RejectsBadOptions) {
  MapOptions o;
  o.width = 0;
  EXPECT_THAT(GenerateMap(o).status().message(),
              testing::HasSubstr("width and height"));
  o = MapOptions{};
  o.kind = MapKind::kMaze;
  o.width = 2;
  o.height = 2;
  EXPECT_FALSE(GenerateMap(o).ok());
  o = MapOptions{};
  o.kind = MapKind::kRandom;
  o.obstacle_probability = 1.5;
  EXPECT_THAT(GenerateMap(o).status().message(),
              testing::HasSubstr("obstacle_probability"));
  EXPECT_FALSE(ParseMapKind("cave").ok());
}

TEST(MapGeneratorsTest, OctileDistance) {
  const GridMap open = Make(MapKind::kOpen, 10, 10, 1);
  EXPECT_NEAR(OctileDistance(open, Cell{1, 1}, Cell{4, 2}), 2 + 1.41421356,
              1e-6);
  // Around a wall cell: no diagonal past its corners, so 4 straight moves.
  GridMap m{3, 3, {Cell{2, 1}}};
  EXPECT_EQ(OctileDistance(m, Cell{1, 1}, Cell{3, 1}), 4);
  GridMap cut{3, 3, {Cell{1, 2}, Cell{2, 1}, Cell{2, 3}, Cell{3, 2}}};
  EXPECT_EQ(OctileDistance(cut, Cell{1, 1}, Cell{2, 2}), -1);
}

// Every problem of a generated .scen is reachable, with the move count the
// generator says, and the file is deterministic.
TEST(MapGeneratorsTest, ScenarioProblemsAreReachable) {
  for (MapKind kind : kKinds) {
    SCOPED_TRACE(std::string(MapKindName(kind)));
    const GridMap map = Make(kind, 48, 40, 5);
    const std::vector<MapProblem> problems = RandomProblems(map, 30, 9);
    ASSERT_EQ(problems.size(), 30u);
    const std::string text = FormatScenarios(map, "m.map", problems);
    EXPECT_EQ(text, FormatScenarios(map, "m.map", RandomProblems(map, 30, 9)));
    absl::StatusOr<std::vector<Scenario>> scen = ParseMovingAiScenarios(text);
    ASSERT_TRUE(scen.ok()) << scen.status();
    ASSERT_EQ(scen->size(), problems.size());
    const std::vector<bool> free = FreeCells(map);
    int last_bucket = 0;
    for (size_t i = 0; i < scen->size(); ++i) {
      const Scenario& s = (*scen)[i];
      EXPECT_GE(s.bucket, last_bucket);
      last_bucket = s.bucket;
      EXPECT_EQ(s.start, problems[i].start);
      EXPECT_EQ(s.goal, problems[i].goal);
      EXPECT_TRUE(free[(s.start.y - 1) * map.width + s.start.x - 1]);
      EXPECT_TRUE(free[(s.goal.y - 1) * map.width + s.goal.x - 1]);
      GridSpec spec;
      spec.width = map.width;
      spec.height = map.height;
      spec.actions = GridActions::kFour;
      spec.start = s.start;
      spec.goals = {s.goal};
      spec.obstacles = map.obstacles;
      absl::StatusOr<int> d = ShortestPathMoves(spec);
      ASSERT_TRUE(d.ok()) << d.status();
      EXPECT_EQ(*d, problems[i].moves);
      EXPECT_GT(s.optimal_length, 0);
      EXPECT_LE(s.optimal_length, *d + 1e-9);
    }
  }
}

TEST(MapGeneratorsTest, ProblemAtDistance) {
  for (MapKind kind : kKinds) {
    SCOPED_TRACE(std::string(MapKindName(kind)));
    const GridMap map = Make(kind, 64, 64, 1);
    absl::StatusOr<MapProblem> p = ProblemAtDistance(map, 100, 1);
    ASSERT_TRUE(p.ok()) << p.status();
    EXPECT_EQ(p->moves, 100);
    EXPECT_EQ(
        BfsDistances(map, p->start)[(p->goal.y - 1) * 64 + (p->goal.x - 1)],
        100);
  }
}

}  // namespace
}  // namespace kplan::mapgen
