// kplan cops on MovingAI maps and scenario files, end to end: the CLI
// binary against a real kplan-server, its jsonl lines parsed back into
// their messages.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "cli_run.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "kplan/v1/cli.pb.h"
#include "kplan/v1/planning.pb.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;
using Result = testing::CliResult;
using testing::RunCli;
using testing::Slurp;

template <typename M>
std::vector<M> ParseLines(const std::string& text) {
  std::vector<M> out;
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    M message;
    const auto status = google::protobuf::util::JsonStringToMessage(
        std::string(line), &message);
    EXPECT_TRUE(status.ok()) << status << "\nline: " << line;
    out.push_back(std::move(message));
  }
  return out;
}

// The map of tests/server/maps_rpc_test.cc; 'T' at (5,5) is blocked.
constexpr char kMap[] =
    "type octile\nheight 6\nwidth 8\nmap\n"
    "@@@@@@@@\n@......@\n@.@@.@.@\n@......@\n@.@.T@.@\n@@@@@@@@\n";

// 0-based: (1,1) -> (6,4) is the (2,2) -> (7,5) of the RPC test; the
// second problem's goal (4,4) is the blocked 'T'; the third is short.
constexpr char kScen[] =
    "version 1\n"
    "0\tsmall.map\t8\t6\t1\t1\t6\t4\t8\n"
    "0\tsmall.map\t8\t6\t1\t1\t4\t4\t6\n"
    "1\tsmall.map\t8\t6\t1\t3\t3\t3\t2\n";

class CliMapsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new testing::TestServer();
    dir_ =
        new std::filesystem::path(std::filesystem::temp_directory_path() /
                                  absl::StrCat("kplan-cli-maps-", ::getpid()));
    std::filesystem::create_directories(*dir_);
    std::ofstream(*dir_ / "small.map") << kMap;
    std::ofstream(*dir_ / "small.scen") << kScen;
  }
  static void TearDownTestSuite() {
    delete server_;
    std::error_code ec;
    std::filesystem::remove_all(*dir_, ec);
    delete dir_;
  }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }

  static Result Cli(std::vector<std::string> args, bool jsonl = true) {
    args.insert(args.begin(), "--server=" + server_->process().address());
    if (jsonl) args.insert(args.begin(), "--format=jsonl");
    return RunCli(args);
  }
  static std::string Path(const std::string& name) {
    return (*dir_ / name).string();
  }
  static std::vector<std::string> Search(std::vector<std::string> more) {
    std::vector<std::string> args = {"cops", "--actions=4", "--table=syn-b4",
                                     "--block=8", "--mode=exact"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }

  static testing::TestServer* server_;
  static std::filesystem::path* dir_;
};

testing::TestServer* CliMapsTest::server_ = nullptr;
std::filesystem::path* CliMapsTest::dir_ = nullptr;

TEST_F(CliMapsTest, CopsOnAMapReturnsShortestPathsInOrder) {
  Result r = Cli(Search({"--map=" + Path("small.map"), "--start=2,2",
                         "--goal=7,5", "--k=2", "--bfs_path"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::CopsResponse> events = ParseLines<v1::CopsResponse>(r.out);
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_summary());
  const v1::Summary& summary = events.back().summary();
  EXPECT_EQ(summary.grid().horizon(), 7);
  EXPECT_EQ(summary.bfs_path().digits(), "00000111");
  double last = -1;
  int solutions = 0;
  for (const v1::CopsResponse& e : events) {
    if (!e.has_solution()) continue;
    ++solutions;
    EXPECT_EQ(e.solution().actions_size(), 8);
    EXPECT_EQ(e.solution().reward(), 1);
    EXPECT_GE(e.solution().complexity(), last - 1e-9);
    last = e.solution().complexity();
  }
  EXPECT_EQ(solutions, 2);
}

TEST_F(CliMapsTest, ScenarioBatchPrintsOneResultPerProblem) {
  Result r = Cli(Search({"--scen=" + Path("small.scen")}));
  // The second problem's goal is blocked: its line carries the error, the
  // batch goes on, and the exit status says that one failed.
  EXPECT_EQ(r.exit_code, 1) << r.err;
  std::vector<v1::ScenarioResult> results =
      ParseLines<v1::ScenarioResult>(r.out);
  ASSERT_EQ(results.size(), 3u) << r.out;
  for (int i = 0; i < 3; ++i) EXPECT_EQ(results[i].index(), i);
  const v1::ScenarioResult& first = results[0];
  EXPECT_EQ(first.line(), 2);
  EXPECT_EQ(first.start().x(), 2);  // 0-based (1,1) is cell (2,2)
  EXPECT_EQ(first.start().y(), 2);
  EXPECT_EQ(first.goal().x(), 7);
  EXPECT_EQ(first.goal().y(), 5);
  EXPECT_EQ(first.scen_optimal_length(), 8);
  EXPECT_EQ(first.shortest_moves(), 8);
  EXPECT_FALSE(first.has_error());
  EXPECT_EQ(first.simplest().actions_size(), 8);
  EXPECT_EQ(first.bfs_path().digits(), "00000111");
  EXPECT_EQ(first.bfs_turns(), 1);
  EXPECT_LE(first.simplest().complexity(),
            first.bfs_path().complexity() + 1e-9);
  EXPECT_EQ(first.stop_reason(), v1::STOP_REASON_FOUND_K);
  EXPECT_GT(first.nodes_expanded(), 0);
  ASSERT_TRUE(results[1].has_error());
  EXPECT_EQ(results[1].error().code(), "INVALID_ARGUMENT");
  EXPECT_THAT(results[1].error().message(), HasSubstr("(5,5)"));
  EXPECT_FALSE(results[2].has_error());
  EXPECT_EQ(results[2].shortest_moves(), 2);

  Result range =
      Cli(Search({"--scen=" + Path("small.scen"), "--scen_range=2:3"}));
  EXPECT_EQ(range.exit_code, 0) << range.err;
  std::vector<v1::ScenarioResult> one =
      ParseLines<v1::ScenarioResult>(range.out);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].index(), 2);

  Result text =
      Cli(Search({"--scen=" + Path("small.scen"), "--scen_range=0:1"}),
          /*jsonl=*/false);
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("[0] bucket 0 (2,2)->(7,5)  8 moves"));
  EXPECT_THAT(text.out, HasSubstr("bfs "));
}

TEST_F(CliMapsTest, ScenarioIndexPlansOneProblemAndDrawsIt) {
  const std::string svg = Path("one.svg");
  Result r = Cli(Search({"--scen=" + Path("small.scen"), "--scen_index=0",
                         "--k=3", "--svg=" + svg}),
                 /*jsonl=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("plain breadth-first search path"));
  const std::string figure = Slurp(svg);
  EXPECT_THAT(figure, HasSubstr("<svg"));
  EXPECT_THAT(figure, HasSubstr("BFS: "));
  EXPECT_THAT(figure, HasSubstr("stroke-dasharray=\"6 4\""));
  // Blocked cells are filled: the top wall is one run of 8 cells.
  EXPECT_THAT(figure, HasSubstr("fill=\"#333\""));
}

TEST_F(CliMapsTest, BadScenarioUsageIsExitTwoNamingTheFlag) {
  Result both = Cli(Search({"--scen=" + Path("small.scen"), "--start=2,2"}));
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.err, HasSubstr("--scen gives the start"));
  Result index =
      Cli(Search({"--scen=" + Path("small.scen"), "--scen_index=3"}));
  EXPECT_EQ(index.exit_code, 2);
  EXPECT_THAT(index.err, HasSubstr("--scen_index must be in [0, 3)"));
  Result range =
      Cli(Search({"--scen=" + Path("small.scen"), "--scen_range=2:9"}));
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_THAT(range.err, HasSubstr("--scen_range"));
  Result svg =
      Cli(Search({"--scen=" + Path("small.scen"), "--svg=" + Path("b.svg")}));
  EXPECT_EQ(svg.exit_code, 2);
  EXPECT_THAT(svg.err, HasSubstr("--svg draws one search"));
  Result missing =
      Cli(Search({"--map=" + Path("nope.map"), "--start=2,2", "--goal=7,5"}));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nope.map"));
}

}  // namespace
}  // namespace kplan
