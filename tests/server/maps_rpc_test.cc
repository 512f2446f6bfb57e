// Grid worlds given as MovingAI maps, against a real kplan-server: the
// default horizon is a shortest path's, COPS returns exactly the shortest
// paths, the plain BFS path comes back with its complexity, and malformed
// maps are refused naming the line and column.
#include <algorithm>
#include <deque>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

// A small map with two ways round two wall segments.
const std::vector<std::string> kRows = {
    "@@@@@@@@",  //
    "@......@",  //
    "@.@@.@.@",  //
    "@......@",  //
    "@.@.T@.@",  //
    "@@@@@@@@",  //
};

std::string MapText(const std::vector<std::string>& rows) {
  return absl::StrCat("type octile\nheight ", rows.size(), "\nwidth ",
                      rows[0].size(), "\nmap\n", absl::StrJoin(rows, "\n"),
                      "\n");
}

v1::Cell CellOf(int x, int y) {
  v1::Cell c;
  c.set_x(x);
  c.set_y(y);
  return c;
}

v1::Automaton MapWorld(const std::string& map, v1::Cell start, v1::Cell goal) {
  v1::Automaton a;
  v1::GridWorld* g = a.mutable_grid();
  g->set_map(map);
  g->set_actions(v1::GRID_ACTION_SET_FOUR);
  *g->mutable_start() = start;
  *g->add_goals() = goal;
  return a;
}

bool Free(const std::vector<std::string>& rows, int x, int y) {
  if (y < 1 || y > static_cast<int>(rows.size()) || x < 1 ||
      x > static_cast<int>(rows[0].size())) {
    return false;
  }
  const char c = rows[y - 1][x - 1];
  return c == '.' || c == 'G' || c == 'S';
}

// Every shortest 4-connected path from start to goal as digit strings
// (0 right, 1 down, 2 left, 3 up), by BFS distances to the goal and a
// depth-first walk down them: written here, independent of the server.
std::set<std::string> AllShortestPaths(const std::vector<std::string>& rows,
                                       v1::Cell start, v1::Cell goal) {
  const int w = rows[0].size(), h = rows.size();
  const int dx[] = {1, 0, -1, 0}, dy[] = {0, 1, 0, -1};
  std::vector<int> dist(w * h, -1);
  auto at = [&](int x, int y) -> int& { return dist[(y - 1) * w + x - 1]; };
  std::deque<std::pair<int, int>> queue = {{goal.x(), goal.y()}};
  at(goal.x(), goal.y()) = 0;
  while (!queue.empty()) {
    auto [x, y] = queue.front();
    queue.pop_front();
    for (int a = 0; a < 4; ++a) {
      const int nx = x + dx[a], ny = y + dy[a];
      if (Free(rows, nx, ny) && at(nx, ny) < 0) {
        at(nx, ny) = at(x, y) + 1;
        queue.push_back({nx, ny});
      }
    }
  }
  std::set<std::string> out;
  std::string path;
  std::function<void(int, int)> walk = [&](int x, int y) {
    if (at(x, y) == 0) {
      out.insert(path);
      return;
    }
    for (int a = 0; a < 4; ++a) {
      const int nx = x + dx[a], ny = y + dy[a];
      if (Free(rows, nx, ny) && at(nx, ny) == at(x, y) - 1) {
        path.push_back(static_cast<char>('0' + a));
        walk(nx, ny);
        path.pop_back();
      }
    }
  };
  walk(start.x(), start.y());
  return out;
}

// Moves of GRID_ACTION_SET_EIGHT in symbol order.
constexpr int kDx8[] = {1, 0, -1, 0, 1, -1, -1, 1};
constexpr int kDy8[] = {0, 1, 0, -1, 1, 1, -1, -1};

// A move from (x, y) by move a with MovingAI's rule, written here: the
// target free and, for a diagonal, both orthogonal cells passed free too.
bool Legal8(const std::vector<std::string>& rows, int x, int y, int a,
            bool cut_corners) {
  const int nx = x + kDx8[a], ny = y + kDy8[a];
  if (!Free(rows, nx, ny)) return false;
  if (kDx8[a] == 0 || kDy8[a] == 0 || cut_corners) return true;
  return Free(rows, nx, y) && Free(rows, x, ny);
}

// Fewest 8-connected moves from start to goal, -1 if none.
int Moves8(const std::vector<std::string>& rows, v1::Cell start, v1::Cell goal,
           bool cut_corners) {
  const int w = rows[0].size(), h = rows.size();
  std::vector<int> dist(w * h, -1);
  std::deque<std::pair<int, int>> queue = {{start.x(), start.y()}};
  dist[(start.y() - 1) * w + start.x() - 1] = 0;
  while (!queue.empty()) {
    auto [x, y] = queue.front();
    queue.pop_front();
    for (int a = 0; a < 8; ++a) {
      if (!Legal8(rows, x, y, a, cut_corners)) continue;
      int& d = dist[(y + kDy8[a] - 1) * w + x + kDx8[a] - 1];
      if (d < 0) {
        d = dist[(y - 1) * w + x - 1] + 1;
        queue.push_back({x + kDx8[a], y + kDy8[a]});
      }
    }
  }
  return dist[(goal.y() - 1) * w + goal.x() - 1];
}

// Every legal 8-move sequence of exactly `moves` moves from start ending
// on the goal: brute force over all sequences (small maps only).
std::set<std::string> AllPaths8(const std::vector<std::string>& rows,
                                v1::Cell start, v1::Cell goal, int moves) {
  std::set<std::string> out;
  std::string path;
  std::function<void(int, int)> walk = [&](int x, int y) {
    if (static_cast<int>(path.size()) == moves) {
      if (x == goal.x() && y == goal.y()) out.insert(path);
      return;
    }
    for (int a = 0; a < 8; ++a) {
      if (!Legal8(rows, x, y, a, /*cut_corners=*/false)) continue;
      path.push_back(static_cast<char>('0' + a));
      walk(x + kDx8[a], y + kDy8[a]);
      path.pop_back();
    }
  };
  walk(start.x(), start.y());
  return out;
}

class MapsRpcTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new testing::TestServer(); }
  static void TearDownTestSuite() { delete server_; }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }

  struct Run {
    std::vector<v1::Solution> solutions;
    v1::Summary summary;
    grpc::Status status;
  };
  static Run Cops(const v1::CopsRequest& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::seconds(60));
    auto reader = server_->stub().Cops(&context, request);
    Run run;
    v1::CopsResponse event;
    while (reader->Read(&event)) {
      if (event.has_solution()) run.solutions.push_back(event.solution());
      if (event.has_summary()) run.summary = event.summary();
    }
    run.status = reader->Finish();
    return run;
  }
  static v1::CopsRequest Request(v1::Automaton automaton,
                                 v1::CopsMode mode = v1::COPS_MODE_EXACT) {
    v1::CopsRequest request;
    *request.mutable_automaton() = std::move(automaton);
    request.mutable_estimator()->set_table("syn-b4");
    request.mutable_estimator()->set_block(8);
    request.set_mode(mode);
    request.mutable_budget()->set_max_results(100000);
    return request;
  }
  static double Complexity(const std::string& digits) {
    v1::EstimateComplexityRequest request;
    request.mutable_estimator()->set_table("syn-b4");
    request.mutable_estimator()->set_block(8);
    request.add_sequences(digits);
    v1::EstimateComplexityResponse response;
    grpc::ClientContext context;
    EXPECT_TRUE(
        server_->stub().EstimateComplexity(&context, request, &response).ok());
    return response.results_size() == 1 ? response.results(0).value() : -1;
  }

  static testing::TestServer* server_;
};

testing::TestServer* MapsRpcTest::server_ = nullptr;

TEST_F(MapsRpcTest, CopsReturnsExactlyTheShortestPathsInOrderOfComplexity) {
  struct Case {
    std::vector<std::string> rows;
    v1::Cell start, goal;
    size_t min_paths;
  };
  const std::vector<Case> cases = {
      {kRows, CellOf(2, 2), CellOf(7, 5), 3},
      // Open, with two obstacles on the way: dozens of shortest paths.
      {{"......", "..@...", "......", "....@.", "......"},
       CellOf(1, 1),
       CellOf(6, 5),
       30},
  };
  for (const Case& c : cases)
    for (v1::CopsMode mode : {v1::COPS_MODE_EXACT, v1::COPS_MODE_PAPER}) {
      SCOPED_TRACE(v1::CopsMode_Name(mode));
      const std::vector<std::string>& rows = c.rows;
      const v1::Cell start = c.start, goal = c.goal;
      const std::set<std::string> expected =
          AllShortestPaths(rows, start, goal);
      ASSERT_GE(expected.size(), c.min_paths);
      const size_t d = expected.begin()->size();
      v1::CopsRequest request =
          Request(MapWorld(MapText(rows), start, goal), mode);
      request.set_include_bfs_path(true);
      Run run = Cops(request);
      ASSERT_TRUE(run.status.ok()) << run.status.error_message();
      EXPECT_EQ(run.summary.stop_reason(), v1::STOP_REASON_EXHAUSTED);
      std::set<std::string> found;
      double last = -1;
      for (const v1::Solution& s : run.solutions) {
        EXPECT_EQ(s.digits().size(), d);
        EXPECT_EQ(s.reward(), 1);
        ASSERT_EQ(s.cells_size(), static_cast<int>(d) + 1);
        EXPECT_EQ(s.cells(d).x(), goal.x());
        EXPECT_EQ(s.cells(d).y(), goal.y());
        EXPECT_TRUE(found.insert(s.digits()).second) << "twice: " << s.digits();
        EXPECT_NEAR(s.complexity(), Complexity(s.digits()), 1e-9);
        if (mode == v1::COPS_MODE_EXACT) {
          EXPECT_GE(s.complexity(), last - 1e-9) << s.digits();
        }
        last = s.complexity();
      }
      EXPECT_EQ(found, expected);
      // The plain planner's path is one of them, with its own complexity.
      ASSERT_TRUE(run.summary.has_bfs_path());
      const v1::Solution& bfs = run.summary.bfs_path();
      EXPECT_TRUE(expected.count(bfs.digits())) << bfs.digits();
      EXPECT_NEAR(bfs.complexity(), Complexity(bfs.digits()), 1e-9);
      // The room as built echoes the map, not an obstacle list.
      EXPECT_EQ(run.summary.grid().map(), MapText(rows));
      EXPECT_EQ(run.summary.grid().obstacles_size(), 0);
      EXPECT_EQ(run.summary.grid().width(), static_cast<int>(rows[0].size()));
      EXPECT_EQ(run.summary.grid().height(), static_cast<int>(rows.size()));
      EXPECT_EQ(run.summary.grid().horizon(), static_cast<int>(d) - 1);
    }
}

TEST_F(MapsRpcTest, BfsPathTakesTheFirstMoveInActionOrder) {
  // From (2,2) to (7,5) a breadth-first search trying right, down, left, up
  // keeps the first parent: it goes right along row 2 as far as it can
  // before going down.
  v1::CopsRequest request =
      Request(MapWorld(MapText(kRows), CellOf(2, 2), CellOf(7, 5)));
  request.set_include_bfs_path(true);
  request.mutable_budget()->set_max_results(1);
  Run run = Cops(request);
  ASSERT_TRUE(run.status.ok()) << run.status.error_message();
  EXPECT_EQ(run.summary.bfs_path().digits(), "00000111");
}

TEST_F(MapsRpcTest, MalformedMapsNameTheLineAndColumn) {
  struct Case {
    std::string map;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", "line 6 column 2"},
      {"type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "line"},
      {"type octile\nheight 2\nwidth 3\nmap\n...\n....\n", "line 6"},
      {"height 2\nwidth 3\nmap\n...\n...\n", "line 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.map);
    Run run = Cops(Request(MapWorld(c.map, CellOf(1, 1), CellOf(3, 1))));
    EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(run.status.error_message(), HasSubstr("automaton.grid.map"));
    EXPECT_THAT(run.status.error_message(), HasSubstr(c.message));
  }
}

TEST_F(MapsRpcTest, MapRequestsAreCheckedBeforeWork) {
  const std::string map = MapText(kRows);
  struct Case {
    v1::CopsRequest request;
    std::string message;
  };
  std::vector<Case> cases;
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(2, 2), CellOf(7, 5)));
    r.mutable_automaton()->mutable_grid()->set_width(8);
    cases.push_back({r, "do not set automaton.grid.width"});
  }
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(1, 1), CellOf(7, 5)));
    cases.push_back({r, "start must not be an obstacle, got (1,1)"});
  }
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(2, 2), CellOf(5, 5)));
    cases.push_back({r, "(5,5)"});  // 'T' is blocked
  }
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(2, 2), CellOf(2, 2)));
    cases.push_back({r, "is a goal"});
  }
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(2, 2), CellOf(7, 5)));
    r.mutable_automaton()->mutable_grid()->clear_start();
    cases.push_back({r, "automaton.grid.start is required"});
  }
  {
    // A goal walled in: no path.
    const std::vector<std::string> rows = {"....", "..@.", ".@.@", "..@."};
    v1::CopsRequest r =
        Request(MapWorld(MapText(rows), CellOf(1, 1), CellOf(3, 3)));
    cases.push_back({r, "no path"});
  }
  {
    v1::CopsRequest r = Request(MapWorld(map, CellOf(2, 2), CellOf(7, 5)));
    r.mutable_automaton()->mutable_grid()->set_horizon(12);
    r.set_include_bfs_path(true);
    cases.push_back({r, "include_bfs_path needs runs as long as a shortest"});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.message);
    Run run = Cops(c.request);
    EXPECT_EQ(run.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_THAT(run.status.error_message(), HasSubstr(c.message));
  }
}

TEST_F(MapsRpcTest, TheSizeCapCountsTheOneStoredLayer) {
  // A server whose cap is 10^5: a 64 x 64 open map with 4 moves stores
  // |S| |A| = 16384 entries, under it, though |S| |A| (T + 1) = 2064384 (a
  // 126-move path) is far above; a 160 x 160 map is refused.
  testing::TestServer small({"--max_automaton_size=100000"});
  ASSERT_TRUE(small.ok());
  auto solve = [&](int side, v1::SolveOptimalResponse* response) {
    std::vector<std::string> rows(side, std::string(side, '.'));
    v1::SolveOptimalRequest request;
    *request.mutable_automaton() =
        MapWorld(MapText(rows), CellOf(1, 1), CellOf(side, side));
    grpc::ClientContext context;
    return small.stub().SolveOptimal(&context, request, response);
  };
  v1::SolveOptimalResponse response;
  const grpc::Status status = solve(64, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.value(), 1);
  EXPECT_EQ(response.grid().horizon(), 125);
  // C(126, 63) shortest paths.
  EXPECT_NEAR(response.optimal_sequences_log2(), 122.18, 0.01);
  const grpc::Status big = solve(160, &response);
  EXPECT_EQ(big.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(big.error_message(),
              HasSubstr("automaton.grid.map line 3: width * height must be <= "
                        "25000 (this server's --max_automaton_size = 100000 "
                        "over 4 actions), got 160 * 160 = 25600 cells"));
}

TEST_F(MapsRpcTest, EightMovesNeverCutCornersAndCopsFindsEveryShortestPath) {
  // A synthetic 8-symbol table for a server of this test's own.
  const std::string table =
      (std::filesystem::temp_directory_path() /
       absl::StrCat("kplan-maps-syn-b8-", ::getpid(), ".kctm"))
          .string();
  ASSERT_TRUE(WriteCtmTable(*testing::MakeTestTable(8, 5, 23), table).ok());
  testing::TestServer server({"--ctm_tables=" + table});
  ASSERT_TRUE(server.ok());
  // Cutting corners, (1,1) -> (5,5) takes 5 moves; without, 8.
  const std::vector<std::string> rows = {".....", ".@.@.", "..@..", ".@...",
                                         "....."};
  const v1::Cell start = CellOf(1, 1), goal = CellOf(5, 5);
  ASSERT_EQ(Moves8(rows, start, goal, /*cut_corners=*/true), 5);
  const int d = Moves8(rows, start, goal, /*cut_corners=*/false);
  ASSERT_EQ(d, 8);
  const std::set<std::string> expected = AllPaths8(rows, start, goal, d);
  ASSERT_GE(expected.size(), 4u);

  v1::CopsRequest request = Request(MapWorld(MapText(rows), start, goal));
  request.mutable_automaton()->mutable_grid()->set_actions(
      v1::GRID_ACTION_SET_EIGHT);
  request.mutable_estimator()->set_table(
      std::filesystem::path(table).stem().string());
  request.mutable_estimator()->set_block(5);
  request.set_include_bfs_path(true);
  grpc::ClientContext context;
  auto reader = server.stub().Cops(&context, request);
  std::set<std::string> found;
  v1::CopsResponse event;
  v1::Summary summary;
  double last = -1;
  while (reader->Read(&event)) {
    if (event.has_solution()) {
      EXPECT_TRUE(found.insert(event.solution().digits()).second);
      EXPECT_GE(event.solution().complexity(), last - 1e-9);
      last = event.solution().complexity();
    }
    if (event.has_summary()) summary = event.summary();
  }
  const grpc::Status status = reader->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(summary.stop_reason(), v1::STOP_REASON_EXHAUSTED);
  EXPECT_EQ(summary.grid().horizon(), d - 1);
  EXPECT_EQ(found, expected);
  EXPECT_TRUE(expected.count(summary.bfs_path().digits()))
      << summary.bfs_path().digits();
  std::filesystem::remove(table);
}

}  // namespace
}  // namespace kplan
