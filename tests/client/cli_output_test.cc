// The kplan CLI's parts without a server: its command-line parser (every
// problem reported, values as given), the protobuf JSON lines, enum names
// of values from a newer server, renderings of cells the server sends, and
// the load report as a message.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "client/command_line.h"
#include "client/loadtest_report.h"
#include "client/output.h"
#include "client/render.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "kplan/v1/cli.pb.h"
#include "kplan/v1/planning.pb.h"

ABSL_FLAG(std::optional<int>, test_count, std::nullopt, "test flag");
ABSL_FLAG(std::optional<double>, test_rate, std::nullopt, "test flag");
ABSL_FLAG(bool, test_switch, false, "test flag");
ABSL_FLAG(std::string, test_name, "", "test flag");
ABSL_FLAG(absl::Duration, test_wait, absl::Seconds(1), "test flag");

namespace kplan::client {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Parses `args` (after a program name) into the flags above.
absl::StatusOr<std::vector<std::string>> Parse(std::vector<std::string> args) {
  absl::SetFlag(&FLAGS_test_count, std::nullopt);
  absl::SetFlag(&FLAGS_test_rate, std::nullopt);
  absl::SetFlag(&FLAGS_test_switch, false);
  absl::SetFlag(&FLAGS_test_name, "");
  args.insert(args.begin(), "kplan");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return ParseCommandLine(static_cast<int>(argv.size()), argv.data());
}

TEST(CommandLineTest, SetsFlagsInEveryFormAndKeepsPositionalsInOrder) {
  auto positional = Parse({"cops", "--test_count=3", "a", "--test_rate", "0.5",
                           "-test_switch", "--test_name=x y", "--", "--b"});
  ASSERT_TRUE(positional.ok()) << positional.status();
  EXPECT_THAT(*positional, ElementsAre("cops", "a", "--b"));
  EXPECT_EQ(absl::GetFlag(FLAGS_test_count), 3);
  EXPECT_EQ(absl::GetFlag(FLAGS_test_rate), 0.5);
  EXPECT_TRUE(absl::GetFlag(FLAGS_test_switch));
  EXPECT_EQ(absl::GetFlag(FLAGS_test_name), "x y");
  ASSERT_TRUE(Parse({"--test_switch", "--notest_switch"}).ok());
  EXPECT_FALSE(absl::GetFlag(FLAGS_test_switch));
}

TEST(CommandLineTest, NotGivenIsNotAValue) {
  ASSERT_TRUE(Parse({"tables"}).ok());
  EXPECT_EQ(absl::GetFlag(FLAGS_test_count), std::nullopt);
  ASSERT_TRUE(Parse({"--test_count=0"}).ok());
  EXPECT_EQ(absl::GetFlag(FLAGS_test_count), 0) << "0 is a value";
}

TEST(CommandLineTest, EveryProblemIsReportedWithTheTextGiven) {
  auto r = Parse({"--test_count=abc", "--nosuch=1",
                  "--test_rate=", "--notest_count", "--test_switch=maybe",
                  "--notest_switch=1", "--test_wait=soon", "--test_name"});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  const std::string m(r.status().message());
  EXPECT_THAT(m, HasSubstr("--test_count must be an integer, got \"abc\""));
  EXPECT_THAT(m, HasSubstr("unknown flag --nosuch"));
  EXPECT_THAT(m, HasSubstr("--test_rate must be a number, got an empty value"));
  EXPECT_THAT(m, HasSubstr("unknown flag --notest_count"));
  EXPECT_THAT(m, HasSubstr("--test_switch must be true or false, got "
                           "\"maybe\""));
  EXPECT_THAT(m, HasSubstr("--notest_switch takes no value"));
  EXPECT_THAT(m, HasSubstr("--test_wait must be a duration such as 10s, got "
                           "\"soon\""));
  EXPECT_THAT(m, HasSubstr("--test_name needs a value"));
  // A control character in the value is escaped in the message.
  auto escaped = Parse({"--test_count=1\n2"});
  ASSERT_FALSE(escaped.ok());
  EXPECT_THAT(escaped.status().message(), HasSubstr("got \"1\\n2\""));
}

TEST(CommandLineTest, RangeErrorsShowTheValueAsGiven) {
  ASSERT_TRUE(Parse({"--test_count=-05"}).ok());
  auto count = FlagAtLeast(FLAGS_test_count, 1);
  ASSERT_FALSE(count.ok());
  EXPECT_EQ(count.status().message(), "--test_count must be >= 1, got -05");
  for (const char* bad : {"nan", "inf", "-inf", "-0.5"}) {
    ASSERT_TRUE(Parse({absl::StrCat("--test_rate=", bad)}).ok()) << bad;
    auto rate = FlagAtLeast(FLAGS_test_rate, 0.0);
    ASSERT_FALSE(rate.ok()) << bad;
    EXPECT_EQ(rate.status().message(),
              absl::StrCat("--test_rate must be finite and >= 0, got ", bad));
  }
  ASSERT_TRUE(Parse({"--test_rate=0"}).ok());
  auto zero = FlagAtLeast(FLAGS_test_rate, 0.0);
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(*zero, 0.0);
  ASSERT_TRUE(Parse({}).ok());
  auto unset = FlagAtLeast(FLAGS_test_count, 1);
  ASSERT_TRUE(unset.ok());
  EXPECT_EQ(*unset, std::nullopt);
}

// The printer's options: .proto names, every field, 64-bit integers as
// strings, non-finite doubles by name; and it parses back.
TEST(OutputTest, JsonLineIsTheProtobufMappingWithEveryField) {
  v1::Solution s;
  s.set_rank(1);
  s.set_complexity(INFINITY);
  s.set_reward(-INFINITY);
  s.set_objective(NAN);
  s.add_action_names("ta\tb\n\"q\"");
  absl::StatusOr<std::string> line = JsonLine(s);
  ASSERT_TRUE(line.ok()) << line.status();
  EXPECT_THAT(*line, HasSubstr("\"rank\":\"1\""));
  EXPECT_THAT(*line, HasSubstr("\"complexity\":\"Infinity\""));
  EXPECT_THAT(*line, HasSubstr("\"reward\":\"-Infinity\""));
  EXPECT_THAT(*line, HasSubstr("\"objective\":\"NaN\""));
  EXPECT_THAT(*line, HasSubstr("\"nodes_expanded\":\"0\""));
  EXPECT_THAT(*line, HasSubstr("\"elapsed_seconds\":0"));
  EXPECT_THAT(*line, HasSubstr("\"cells\":[]"));
  EXPECT_EQ(line->find('\n'), std::string::npos);
  v1::Solution back;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(*line, &back, options).ok());
  EXPECT_EQ(back.action_names(0), "ta\tb\n\"q\"");
  EXPECT_EQ(back.complexity(), INFINITY);
  EXPECT_TRUE(std::isnan(back.objective()));

  v1::Summary unknown;
  unknown.set_stop_reason(static_cast<v1::StopReason>(7));
  line = JsonLine(unknown);
  ASSERT_TRUE(line.ok());
  EXPECT_THAT(*line, HasSubstr("\"stop_reason\":7"));
}

TEST(RenderTest, UnknownStopReasonsPrintAsTheirNumber) {
  EXPECT_EQ(StopName(v1::STOP_REASON_NODE_LIMIT), "NODE_LIMIT");
  EXPECT_EQ(StopName(static_cast<v1::StopReason>(7)), "7");
  EXPECT_EQ(StopName(static_cast<v1::StopReason>(-3)), "-3");
}

v1::Cell CellAt(int x, int y) {
  v1::Cell c;
  c.set_x(x);
  c.set_y(y);
  return c;
}

v1::GridWorld Room(int width, int height) {
  v1::GridWorld g;
  g.set_width(width);
  g.set_height(height);
  *g.add_goals() = CellAt(width, height);
  return g;
}

TEST(RenderTest, AsciiRoomMarksThePathsStartAndSkipsCellsOutsideTheRoom) {
  const v1::GridWorld g = Room(3, 2);
  EXPECT_EQ(AsciiRoom(g, {CellAt(2, 1), CellAt(3, 1), CellAt(3, 2)}),
            ".S1\n..G\n");
  EXPECT_EQ(AsciiRoom(g, {CellAt(0, 1), CellAt(9, 9), CellAt(1, -4)}),
            "...\n..G\n");
}

// Values land at the cells the server gives for the states, whatever the
// numbering: here states run column by column.
TEST(RenderTest, HeatMapDrawsEachValueAtItsStatesCell) {
  const v1::GridWorld g = Room(2, 2);
  google::protobuf::RepeatedPtrField<v1::Cell> cells;
  *cells.Add() = CellAt(1, 1);
  *cells.Add() = CellAt(1, 2);
  *cells.Add() = CellAt(2, 1);
  *cells.Add() = CellAt(2, 2);
  // Low at (1,2) only; the other three high.
  const std::string svg = SvgHeatMap(g, {5, 1, 5, 5}, cells, {}, {}, "t");
  const double cell = 240;  // 480 px / 2 cells
  const std::string low = absl::StrFormat(
      "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
      "fill=\"rgb(40,60,240)\"/>",
      30.0, 30.0 + cell, cell, cell);
  EXPECT_THAT(svg, HasSubstr(low)) << svg;
  EXPECT_THAT(svg, HasSubstr("V_0 from 1 (blue) to 5 (red)"));
  EXPECT_THAT(svg, ::testing::Not(HasSubstr("#bbbbbb")));
  // Without cells nothing is placed: every cell grey.
  const std::string none = SvgHeatMap(g, {5, 1, 5, 5}, {}, {}, {}, "t");
  EXPECT_THAT(none, HasSubstr("#bbbbbb"));
  EXPECT_THAT(none, ::testing::Not(HasSubstr("rgb(")));
}

TEST(LoadReportTest, MessageHasKindsErrorsAndTheRssVerdict) {
  LoadReport r;
  r.streams = 2;
  r.elapsed_seconds = 2;
  r.streams_completed = 4;
  r.results = 10;
  r.kinds["cops"].latencies_ms = {3, 1, 2};
  r.kinds["solve"].errors["UNAVAILABLE"] = 2;
  r.rss_source = "pid 1";
  for (int i = 0; i < 8; ++i) r.rss_bytes.push_back(100e6 + i * 50e6);
  const v1::LoadtestReport m = ReportMessage(r);
  EXPECT_EQ(m.streams_per_second(), 2);
  EXPECT_EQ(m.results_per_second(), 5);
  EXPECT_EQ(m.errors(), 2);
  ASSERT_TRUE(m.kinds().contains("cops"));
  EXPECT_EQ(m.kinds().at("cops").ok(), 3);
  EXPECT_EQ(m.kinds().at("cops").p50_ms(), 2);
  EXPECT_EQ(m.kinds().at("cops").max_ms(), 3);
  EXPECT_EQ(m.kinds().at("solve").errors().at("UNAVAILABLE"), 2);
  EXPECT_EQ(m.rss().verdict(), v1::LOADTEST_RSS_VERDICT_GROWING);
  EXPECT_EQ(m.rss().slope_t(), INFINITY) << "a perfectly straight rise";
  absl::StatusOr<std::string> line = JsonLine(m);
  ASSERT_TRUE(line.ok());
  EXPECT_THAT(*line, HasSubstr("\"slope_t\":\"Infinity\""));
  EXPECT_THAT(*line, HasSubstr("\"verdict\":\"LOADTEST_RSS_VERDICT_GROWING\""));
  LoadReport no_probe;
  EXPECT_FALSE(ReportMessage(no_probe).has_rss());
}

}  // namespace
}  // namespace kplan::client
