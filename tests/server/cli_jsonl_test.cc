// `kplan --format jsonl` against a real kplan-server: every subcommand's
// every stdout line parses back into its message with protobuf's JSON parser
// (unknown fields refused), errors are one CliError line on stderr, and the
// exit status is 0 / 1 (server error) / 2 (bad usage).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "cli_run.h"
#include "core/complexity/bdm.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "grpc/health/v1/health.pb.h"
#include "gtest/gtest.h"
#include "kplan/v1/cli.pb.h"
#include "kplan/v1/complexity.pb.h"
#include "kplan/v1/planning.pb.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Not;

using Result = testing::CliResult;
using testing::RunCli;
using testing::Slurp;

std::vector<std::string> Lines(const std::string& text) {
  return absl::StrSplit(text, '\n', absl::SkipEmpty());
}

// Every line of `text` as a message of type M; a line that does not parse
// (or has a field M does not know) fails the test.
template <typename M>
std::vector<M> ParseLines(const std::string& text) {
  std::vector<M> out;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  for (const std::string& line : Lines(text)) {
    M message;
    const auto status =
        google::protobuf::util::JsonStringToMessage(line, &message, options);
    EXPECT_TRUE(status.ok()) << status << "\nline: " << line;
    out.push_back(std::move(message));
  }
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'),
            static_cast<long>(out.size()))
      << "one message per line, each ending in a newline:\n"
      << text;
  return out;
}

// The one CliError line a failure prints on stderr in jsonl.
v1::CliError ParseError(const std::string& err) {
  std::vector<v1::CliError> errors = ParseLines<v1::CliError>(err);
  EXPECT_EQ(errors.size(), 1u) << "stderr:\n" << err;
  return errors.empty() ? v1::CliError() : errors[0];
}

class CliJsonlTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new testing::TestServer(); }
  static void TearDownTestSuite() { delete server_; }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }

  // `args` after --server and --format=jsonl.
  static Result Jsonl(std::vector<std::string> args) {
    args.insert(args.begin(),
                {"--server=" + server_->process().address(), "--format=jsonl"});
    return RunCli(args);
  }
  // The paper's small room with four moves, and for searches the
  // alphabet-4 table.
  static std::vector<std::string> Grid(std::vector<std::string> more = {}) {
    std::vector<std::string> args = {"--preset=eval1", "--grid=4",
                                     "--actions=4"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  static std::vector<std::string> Room(std::vector<std::string> more = {}) {
    std::vector<std::string> args = Grid({"--table=syn-b4", "--block=8"});
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
  static std::vector<std::string> Cat(std::vector<std::string> a,
                                      const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }

  static testing::TestServer* server_;
};

testing::TestServer* CliJsonlTest::server_ = nullptr;

TEST_F(CliJsonlTest, ComplexityPrintsOneSequenceComplexityPerInputInOrder) {
  const std::vector<std::string> seqs = {"0123012301", "0000", "3210"};
  // --batch=2: two requests; the index runs on over both.
  Result r = Jsonl(Cat({"complexity", "--table=syn-b4", "--partition=recursive",
                        "--block=4", "--blocks", "--batch=2"},
                       seqs));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::vector<v1::SequenceComplexity> lines =
      ParseLines<v1::SequenceComplexity>(r.out);
  ASSERT_EQ(lines.size(), seqs.size());
  auto local =
      BdmEstimator::Create(server_->b4(), {Partition::kRecursive, 4, 2, 1});
  for (size_t i = 0; i < seqs.size(); ++i) {
    EXPECT_EQ(lines[i].index(), static_cast<int64_t>(i));
    EXPECT_EQ(lines[i].sequence(), seqs[i]);
    EXPECT_EQ(lines[i].result().value(),
              local->EstimateUnchecked(*ParseDigits(seqs[i], 4)))
        << "the printer's doubles round-trip exactly";
    EXPECT_GT(lines[i].result().blocks_size(), 0);
  }
  // 64-bit integers are JSON strings; every field is present.
  EXPECT_THAT(Lines(r.out)[2], HasSubstr("\"index\":\"2\""));
  EXPECT_THAT(Lines(r.out)[0], HasSubstr("\"count\":\""));

  Result plain = Jsonl({"complexity", "--table=syn-b2", "0101"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_THAT(plain.out, HasSubstr("\"blocks\":[]"))
      << "fields at their default are printed";
}

TEST_F(CliJsonlTest, TablesPrintsTheListTablesResponse) {
  Result r = Jsonl({"tables"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::ListTablesResponse> lines =
      ParseLines<v1::ListTablesResponse>(r.out);
  ASSERT_EQ(lines.size(), 1u);
  std::vector<std::string> names;
  for (const v1::TableInfo& t : lines[0].tables()) {
    names.push_back(t.name());
    EXPECT_GT(t.rows(), 0u);
  }
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("syn-b2", "syn-b4"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\"rows\":\"[0-9]+\""));
  EXPECT_THAT(r.out, HasSubstr("\"max_length\":"));  // snake_case keys
}

TEST_F(CliJsonlTest, HealthPrintsTheHealthCheckResponse) {
  Result r = Jsonl({"health"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<grpc::health::v1::HealthCheckResponse> lines =
      ParseLines<grpc::health::v1::HealthCheckResponse>(r.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].status(), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_EQ(r.out, "{\"status\":\"SERVING\"}\n");
}

TEST_F(CliJsonlTest, SolvePrintsOneSolveOptimalResponse) {
  Result r = Jsonl(Cat({"solve"}, Grid()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::SolveOptimalResponse> lines =
      ParseLines<v1::SolveOptimalResponse>(r.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].value(), 1);
  EXPECT_GT(lines[0].optimal_sequences(), 0u);
  EXPECT_THAT(r.out,
              ::testing::ContainsRegex("\"optimal_sequences\":\"[0-9]+\""));
  EXPECT_THAT(r.out, HasSubstr("\"values\":[]"));
  EXPECT_TRUE(lines[0].has_grid());

  Result values = Jsonl(Cat({"solve", "--values"}, Grid()));
  ASSERT_EQ(values.exit_code, 0) << values.err;
  std::vector<v1::SolveOptimalResponse> with =
      ParseLines<v1::SolveOptimalResponse>(values.out);
  ASSERT_EQ(with.size(), 1u);
  EXPECT_EQ(with[0].values_size(), 16);  // 4 x 4 room
  EXPECT_EQ(with[0].optimal_sequences(), lines[0].optimal_sequences());
}

TEST_F(CliJsonlTest, CopsPrintsEveryCopsResponseAsReceived) {
  Result r = Jsonl(Cat({"cops"}, Room({"--k=3"})));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::vector<v1::CopsResponse> events = ParseLines<v1::CopsResponse>(r.out);
  ASSERT_FALSE(events.empty());
  int64_t solutions = 0;
  for (const v1::CopsResponse& e : events) {
    if (e.has_solution()) {
      ++solutions;
      EXPECT_EQ(e.solution().rank(), solutions);
      EXPECT_EQ(e.solution().actions_size(), e.solution().cells_size() - 1);
      EXPECT_TRUE(e.solution().action_names().empty())
          << "names are in the summary unless --action_names";
    }
  }
  ASSERT_TRUE(events.back().has_summary()) << r.out;
  const v1::Summary& summary = events.back().summary();
  EXPECT_EQ(solutions, 3);
  EXPECT_EQ(summary.progress().solutions(), solutions);
  EXPECT_EQ(summary.stop_reason(), v1::STOP_REASON_FOUND_K);
  EXPECT_THAT(summary.action_names(),
              ElementsAre("right", "down", "left", "up"));
  EXPECT_THAT(r.out, HasSubstr("\"rank\":\"1\""));
  EXPECT_THAT(r.out, HasSubstr("\"stop_reason\":\"STOP_REASON_FOUND_K\""));

  Result named = Jsonl(Cat({"cops", "--action_names"}, Room({"--k=1"})));
  ASSERT_EQ(named.exit_code, 0) << named.err;
  std::vector<v1::CopsResponse> named_events =
      ParseLines<v1::CopsResponse>(named.out);
  ASSERT_GE(named_events.size(), 2u);
  ASSERT_TRUE(named_events[0].has_solution());
  const v1::Solution& first = named_events[0].solution();
  ASSERT_EQ(first.action_names_size(), first.actions_size());
  for (int i = 0; i < first.actions_size(); ++i) {
    EXPECT_EQ(first.action_names(i), summary.action_names(first.actions(i)));
  }
}

TEST_F(CliJsonlTest, PlanPrintsEveryPlanResponseAsReceived) {
  Result r = Jsonl(Cat({"plan", "--beta=0.02"}, Room({"--k=2"})));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::PlanResponse> events = ParseLines<v1::PlanResponse>(r.out);
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_summary());
  int64_t solutions = 0;
  double last = INFINITY;
  for (const v1::PlanResponse& e : events) {
    if (!e.has_solution()) continue;
    ++solutions;
    EXPECT_LE(e.solution().objective(), last) << "non-increasing objective";
    last = e.solution().objective();
    EXPECT_DOUBLE_EQ(e.solution().objective(),
                     e.solution().reward() - 0.02 * e.solution().complexity());
  }
  EXPECT_EQ(solutions, 2);
  EXPECT_EQ(events.back().summary().progress().solutions(), solutions);
}

// A budget stop is no error: the summary says it, and in jsonl nothing but
// JSON is printed (no note on stderr).
TEST_F(CliJsonlTest, BudgetStopIsInTheSummaryWithNothingOnStderr) {
  Result r = Jsonl({"cops", "--preset=eval1", "--grid=12", "--actions=4",
                    "--table=syn-b4", "--block=8", "--k=100000",
                    "--max_nodes=200000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  std::vector<v1::CopsResponse> events = ParseLines<v1::CopsResponse>(r.out);
  ASSERT_GE(events.size(), 2u);
  ASSERT_TRUE(events.back().has_summary());
  EXPECT_EQ(events.back().summary().stop_reason(), v1::STOP_REASON_NODE_LIMIT);
}

TEST_F(CliJsonlTest, ScapPrintsEveryScapResponseWithNonFiniteDoubles) {
  // Limit 0 everywhere: no plan from any state, V_0 = -inf.
  Result r = Jsonl(
      Cat({"scap", "--stage_length=4", "--limits=0", "--values"}, Room()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::ScapResponse> events = ParseLines<v1::ScapResponse>(r.out);
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_result()) << r.out;
  int results = 0;
  for (const v1::ScapResponse& e : events) results += e.has_result();
  EXPECT_EQ(results, 1);
  const v1::ScapResult& result = events.back().result();
  ASSERT_EQ(result.values_size(), 16);
  for (double v : result.values()) EXPECT_EQ(v, -INFINITY);
  EXPECT_THAT(r.out, HasSubstr("\"-Infinity\""));
  ASSERT_GE(result.plans_size(), 1);
  EXPECT_FALSE(result.plans(0).feasible());
  EXPECT_THAT(r.out, ::testing::ContainsRegex(
                         "\"admissible_sequences\":\\[\"[0-9]+\""));

  Result open =
      Jsonl(Cat({"scap", "--stage_length=4", "--limits=inf"}, Room()));
  ASSERT_EQ(open.exit_code, 0) << open.err;
  std::vector<v1::ScapResponse> open_events =
      ParseLines<v1::ScapResponse>(open.out);
  ASSERT_FALSE(open_events.empty());
  ASSERT_TRUE(open_events.back().has_result());
  ASSERT_GE(open_events.back().result().plans_size(), 1);
  const v1::ScapPlan& plan = open_events.back().result().plans(0);
  EXPECT_TRUE(plan.feasible());
  EXPECT_EQ(plan.reward(), 1);
  EXPECT_THAT(open.out, HasSubstr("\"values\":[]"));
}

// Action names with a tab, a newline, a quote, a backslash and non-ASCII
// letters come back exactly: the printer escapes, the parser unescapes.
TEST_F(CliJsonlTest, ActionNamesWithControlCharactersRoundTrip) {
  const std::vector<std::string> names = {"ta\tb", "new\nline", "qu\"o\\te",
                                          "\xc3\xbcnic\xc3\xb8"
                                          "de \xe2\x86\x92"};
  v1::CopsRequest spec;
  v1::InlineAutomaton* a = spec.mutable_automaton()->mutable_inline_();
  a->set_num_states(3);
  for (const std::string& n : names) a->add_action_names(n);
  a->set_horizon(3);
  a->set_start_state(0);
  v1::NextLayer* next = a->add_next();
  v1::RewardLayer* reward = a->add_reward();
  for (int s = 0; s < 3; ++s) {
    for (int action = 0; action < 4; ++action) {
      next->add_states((s + action) % 3);
      reward->add_values((s + action) % 3 == 2 ? 1 : 0);
    }
  }
  spec.mutable_estimator()->set_table("syn-b4");
  spec.mutable_estimator()->set_block(4);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(spec, &json).ok());
  const std::string path = absl::StrCat(
      ::testing::TempDir(), "/kplan-jsonl-names-", ::getpid(), ".json");
  std::ofstream(path) << json;
  Result r = Jsonl({"cops", "--spec=" + path, "--k=2", "--action_names"});
  std::remove(path.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).size(),
            static_cast<size_t>(std::count(r.out.begin(), r.out.end(), '\n')))
      << "no raw newline inside a line";
  std::vector<v1::CopsResponse> events = ParseLines<v1::CopsResponse>(r.out);
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_summary());
  EXPECT_THAT(events.back().summary().action_names(),
              ElementsAre(names[0], names[1], names[2], names[3]));
  int solutions = 0;
  for (const v1::CopsResponse& e : events) {
    if (!e.has_solution()) continue;
    ++solutions;
    ASSERT_EQ(e.solution().action_names_size(), e.solution().actions_size());
    for (int i = 0; i < e.solution().actions_size(); ++i) {
      EXPECT_EQ(e.solution().action_names(i), names[e.solution().actions(i)]);
    }
  }
  EXPECT_EQ(solutions, 2);
}

// The client numbers no states: start cells go to the server as cells
// (--start_cell, --starts), the goal as a position (--goal corner|center),
// and the server's answers carry cells beside states.
TEST_F(CliJsonlTest, StartCellsAndGoalPositionsAreTheServers) {
  Result solve = Jsonl({"solve", "--preset=eval1", "--grid=4", "--actions=4",
                        "--start_cell=2,1", "--goal=center", "--values"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  std::vector<v1::SolveOptimalResponse> lines =
      ParseLines<v1::SolveOptimalResponse>(solve.out);
  ASSERT_EQ(lines.size(), 1u);
  const v1::SolveOptimalResponse& r = lines[0];
  EXPECT_EQ(r.start_cell().x(), 2);
  EXPECT_EQ(r.start_cell().y(), 1);
  ASSERT_EQ(r.grid().goals_size(), 1);
  EXPECT_EQ(r.grid().goals(0).x(), 2);  // (4 + 1) / 2
  EXPECT_EQ(r.grid().goals(0).y(), 2);
  ASSERT_EQ(r.state_cells_size(), r.values_size());
  ASSERT_EQ(r.values_size(), 16);
  std::set<std::pair<int, int>> cells;
  for (const v1::Cell& c : r.state_cells()) cells.insert({c.x(), c.y()});
  EXPECT_EQ(cells.size(), 16u) << "one state per cell";
  ASSERT_LT(r.start_state(), r.state_cells_size());
  EXPECT_EQ(r.state_cells(r.start_state()).x(), 2);
  EXPECT_EQ(r.state_cells(r.start_state()).y(), 1);

  // A preset's size is the server's: the corner is the room's own.
  Result corner =
      Jsonl({"solve", "--preset=eval2-center", "--actions=4", "--goal=corner"});
  ASSERT_EQ(corner.exit_code, 0) << corner.err;
  std::vector<v1::SolveOptimalResponse> room =
      ParseLines<v1::SolveOptimalResponse>(corner.out);
  ASSERT_EQ(room.size(), 1u);
  ASSERT_EQ(room[0].grid().goals_size(), 1);
  EXPECT_EQ(room[0].grid().goals(0).x(), room[0].grid().width());
  EXPECT_EQ(room[0].grid().goals(0).y(), room[0].grid().height());
  EXPECT_GT(room[0].grid().width(), 4);

  Result cops = Jsonl(Cat({"cops", "--start_cell=3,2"}, Room({"--k=1"})));
  ASSERT_EQ(cops.exit_code, 0) << cops.err;
  std::vector<v1::CopsResponse> events = ParseLines<v1::CopsResponse>(cops.out);
  ASSERT_EQ(events.size(), 2u);
  ASSERT_TRUE(events[0].has_solution());
  ASSERT_GT(events[0].solution().cells_size(), 0);
  EXPECT_EQ(events[0].solution().cells(0).x(), 3);
  EXPECT_EQ(events[0].solution().cells(0).y(), 2);
  ASSERT_TRUE(events[1].has_summary());
  EXPECT_EQ(events[1].summary().start_cell().x(), 3);
  EXPECT_EQ(events[1].summary().start_cell().y(), 2);

  Result scap = Jsonl(Cat({"scap", "--stage_length=4", "--limits=inf",
                           "--values", "--starts=1,1;4,3"},
                          Room()));
  ASSERT_EQ(scap.exit_code, 0) << scap.err;
  std::vector<v1::ScapResponse> scap_events =
      ParseLines<v1::ScapResponse>(scap.out);
  ASSERT_FALSE(scap_events.empty());
  ASSERT_TRUE(scap_events.back().has_result());
  const v1::ScapResult& result = scap_events.back().result();
  ASSERT_EQ(result.plans_size(), 2);
  ASSERT_EQ(result.state_cells_size(), result.values_size());
  const std::pair<int, int> starts[] = {{1, 1}, {4, 3}};
  for (int i = 0; i < 2; ++i) {
    const v1::ScapPlan& plan = result.plans(i);
    EXPECT_EQ(plan.start_cell().x(), starts[i].first) << i;
    EXPECT_EQ(plan.start_cell().y(), starts[i].second) << i;
    ASSERT_LT(plan.start_state(), result.state_cells_size());
    EXPECT_EQ(result.state_cells(plan.start_state()).x(), starts[i].first);
    EXPECT_EQ(result.state_cells(plan.start_state()).y(), starts[i].second);
    ASSERT_GT(plan.cells_size(), 0);
    EXPECT_EQ(plan.cells(0).x(), starts[i].first);
  }

  // A start cell outside the room is the server's INVALID_ARGUMENT.
  Result outside = Jsonl(Cat({"cops", "--start_cell=9,9"}, Room({"--k=1"})));
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_EQ(ParseError(outside.err).code(), "INVALID_ARGUMENT");
}

// solve/scap --svg draw V_0 at the cells the server gives for the states.
TEST_F(CliJsonlTest, HeatMapsAreDrawnFromStateCells) {
  const std::string svg = absl::StrCat(::testing::TempDir(), "/kplan-jsonl-",
                                       ::getpid(), "-heat.svg");
  // The small room: every cell has a state, and V_0 is finite everywhere
  // (the goal is reachable within the horizon), not the same everywhere.
  Result solve = Jsonl(Cat({"solve", "--svg=" + svg}, Grid()));
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  std::vector<v1::SolveOptimalResponse> lines =
      ParseLines<v1::SolveOptimalResponse>(solve.out);
  ASSERT_EQ(lines.size(), 1u);
  const std::string figure = Slurp(svg);
  std::remove(svg.c_str());
  double lo = INFINITY, hi = -INFINITY;
  for (double v : lines[0].values()) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  ASSERT_LT(lo, hi);
  EXPECT_THAT(figure, HasSubstr(absl::StrFormat(
                          "V_0 from %.3g (blue) to %.3g (red)", lo, hi)));
  EXPECT_THAT(figure, HasSubstr("rgb(")) << "cells coloured by value";
  EXPECT_THAT(figure, Not(HasSubstr("#bbbbbb"))) << "no cell without a value";
}

TEST_F(CliJsonlTest, LoadtestPrintsOneLoadtestReport) {
  Result r = Jsonl(Cat(
      {"loadtest", "--k=2", "--streams=1", "--unary_rate=20", "--duration=1s"},
      Room()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<v1::LoadtestReport> lines = ParseLines<v1::LoadtestReport>(r.out);
  ASSERT_EQ(lines.size(), 1u);
  const v1::LoadtestReport& report = lines[0];
  EXPECT_EQ(report.streams(), 1);
  EXPECT_EQ(report.errors(), 0);
  EXPECT_GT(report.streams_completed(), 0);
  EXPECT_EQ(report.results(), 2 * report.streams_completed());
  ASSERT_TRUE(report.kinds().contains("cops"));
  EXPECT_EQ(report.kinds().at("cops").ok(), report.streams_completed());
  EXPECT_TRUE(report.kinds().contains("estimate"));
  EXPECT_TRUE(report.kinds().contains("solve"));
  EXPECT_FALSE(report.has_rss()) << "no probe given";
  EXPECT_THAT(r.out, HasSubstr("\"unary_sent\":\""));
}

TEST_F(CliJsonlTest, ServerErrorIsOneCliErrorLineAndExitOne) {
  Result r = Jsonl(Cat({"cops"}, Room({"--table=nope"})));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  const v1::CliError error = ParseError(r.err);
  EXPECT_EQ(error.code(), "INVALID_ARGUMENT");
  EXPECT_EQ(error.code_number(), 3);
  EXPECT_EQ(error.exit_status(), 1);
  EXPECT_THAT(error.message(), HasSubstr("estimator.table \"nope\""));

  Result complexity = Jsonl({"complexity", "--table=syn-b2", "0102"});
  EXPECT_EQ(complexity.exit_code, 1);
  EXPECT_EQ(complexity.out, "");
  EXPECT_THAT(ParseError(complexity.err).message(),
              HasSubstr("sequences[0]: symbol '2' at position 3"));
}

TEST_F(CliJsonlTest, UsageErrorIsOneCliErrorLineAndExitTwo) {
  const std::vector<std::vector<std::string>> cases = {
      Cat({"cops"}, Room({"--k=0"})),
      Cat({"cops"}, Room({"--k=abc"})),
      Cat({"cops", "--nosuch"}, Room()),
      Cat({"solve"}, Room()),  // solve takes no estimator flags
      {"tables", "--k=3"},
      {"frobnicate"},
      {"complexity"}};
  for (const std::vector<std::string>& args : cases) {
    Result r = Jsonl(args);
    EXPECT_EQ(r.exit_code, 2) << absl::StrJoin(args, " ") << "\n" << r.err;
    EXPECT_EQ(r.out, "");
    const v1::CliError error = ParseError(r.err);
    EXPECT_EQ(error.code(), "INVALID_ARGUMENT");
    EXPECT_EQ(error.code_number(), 3);
    EXPECT_EQ(error.exit_status(), 2);
    EXPECT_FALSE(error.message().empty());
  }
  // --format itself comes after the bad flag: still one JSON line.
  Result late = RunCli({"--beta=abc", "--format=jsonl", "plan"});
  EXPECT_EQ(late.exit_code, 2);
  EXPECT_THAT(ParseError(late.err).message(), HasSubstr("\"abc\""));
}

TEST(CliJsonlNoServerTest, UnreachableServerIsACliErrorUnavailable) {
  Result r = RunCli({"--server=127.0.0.1:1", "--timeout_ms=2000",
                     "--format=jsonl", "tables"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  const v1::CliError error = ParseError(r.err);
  EXPECT_EQ(error.code(), "UNAVAILABLE");
  EXPECT_EQ(error.code_number(), 14);
}

}  // namespace
}  // namespace kplan
