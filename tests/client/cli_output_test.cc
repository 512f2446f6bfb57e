// The kplan CLI's parts without a server: its command line (every
// problem reported, values as given), the protobuf JSON lines, enum names
// of values from a newer server, renderings of cells the server sends, and
// the load report as a message.
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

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

namespace kplan::client {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

struct TestFlags {
  std::optional<int> count;
  std::optional<double> rate;
  bool on = false;
  std::string name;
  absl::Duration wait = absl::Seconds(1);
};

int RunTest(const TestFlags&, const CommonFlags&,
            const std::vector<std::string>&) {
  return 0;
}

// A program with a subcommand "cops" taking the test flags, and "tables"
// taking none; a new one for each parse.
class CommandLineTest : public ::testing::Test {
 protected:
  // Parses `args` (after a program name); flags_ holds the flags set.
  absl::StatusOr<CommandLine::Parsed> Parse(std::vector<std::string> args) {
    line_ =
        std::make_unique<CommandLine>("kplan", "1.2.3", "A test program.", "");
    Command& cops = line_->Add("cops", "With the test flags");
    flags_ = cops.Runs(RunTest);
    cops.Integer("test_count", &flags_->count, 0, "test flag");
    cops.Number("test_rate", &flags_->rate, 0.0, "test flag");
    cops.Bool("test_switch", &flags_->on, "test flag");
    cops.Text("test_name", &flags_->name, "test flag");
    cops.Duration("test_wait", &flags_->wait, "test flag");
    line_->Add("tables", "No flags of its own")
        .Runs([](const CommonFlags&, const std::vector<std::string>&) {
          return 0;
        });
    args.insert(args.begin(), "kplan");
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return line_->Parse(static_cast<int>(argv.size()), argv.data());
  }

  // The error of parsing `args`, which must fail.
  std::string Error(std::vector<std::string> args) {
    auto parsed = Parse(std::move(args));
    if (parsed.ok()) return "(parsed)";
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(parsed.status().message());
  }

  std::unique_ptr<CommandLine> line_;
  TestFlags* flags_ = nullptr;
};

TEST_F(CommandLineTest, SetsFlagsInEveryFormAndKeepsPositionalsInOrder) {
  auto parsed = Parse({"--test_count=3", "cops", "a", "--test_rate", "0.5",
                       "--test_switch", "--test_name=x y", "--", "--b"});
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_NE(parsed->command, nullptr);
  EXPECT_EQ(parsed->command->name(), "cops");
  EXPECT_THAT(parsed->args, ElementsAre("a", "--b"));
  EXPECT_EQ(flags_->count, 3);
  EXPECT_EQ(flags_->rate, 0.5);
  EXPECT_TRUE(flags_->on);
  EXPECT_EQ(flags_->name, "x y");
  EXPECT_EQ(GivenText("test_rate"), "0.5");
}

TEST_F(CommandLineTest, TheLastOccurrenceWinsAndNoNegatesABoolean) {
  ASSERT_TRUE(Parse({"--test_switch", "cops", "--test_count=1", "--test_count",
                     "2", "--notest_switch"})
                  .ok());
  EXPECT_EQ(flags_->count, 2);
  EXPECT_FALSE(flags_->on);
  ASSERT_TRUE(Parse({"cops", "--notest_switch", "--test_switch=yes"}).ok());
  EXPECT_TRUE(flags_->on);
}

TEST_F(CommandLineTest, NotGivenIsNotAValue) {
  ASSERT_TRUE(Parse({"cops"}).ok());
  EXPECT_EQ(flags_->count, std::nullopt);
  EXPECT_EQ(flags_->wait, absl::Seconds(1)) << "a default stays";
  ASSERT_TRUE(Parse({"cops", "--test_count=0"}).ok());
  EXPECT_EQ(flags_->count, 0) << "0 is a value";
}

TEST_F(CommandLineTest, EveryProblemIsReportedWithTheTextGiven) {
  const std::string m =
      Error({"cops", "--test_count=abc", "--nosuch=1",
             "--test_rate=", "--notest_count", "--test_switch=maybe",
             "--notest_switch=1", "--test_wait=soon", "--test_name"});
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
  EXPECT_THAT(Error({"cops", "--test_count=1\n2"}), HasSubstr("got \"1\\n2\""));
  // A missing value is not taken from the next flag.
  EXPECT_THAT(Error({"cops", "--test_count", "--test_switch"}),
              HasSubstr("--test_count must be an integer, got an empty value"));
}

TEST_F(CommandLineTest, RangeErrorsShowTheValueAsGiven) {
  EXPECT_EQ(Error({"cops", "--test_count=-05"}),
            "--test_count must be >= 0, got -05");
  for (const char* bad : {"nan", "inf", "-inf", "-0.5"}) {
    EXPECT_EQ(Error({"cops", absl::StrCat("--test_rate=", bad)}),
              absl::StrCat("--test_rate must be finite and >= 0, got ", bad));
  }
  EXPECT_EQ(Error({"cops", "--test_wait=0s"}),
            "--test_wait must be finite and > 0, got 0s");
  ASSERT_TRUE(Parse({"cops", "--test_rate=0"}).ok());
  EXPECT_EQ(flags_->rate, 0.0);
}

// A flag of another subcommand is refused wherever it is given; one no
// subcommand knows is unknown.
TEST_F(CommandLineTest, FlagsTheSubcommandDoesNotTakeAreRefused) {
  EXPECT_THAT(Error({"tables", "--test_count=1"}),
              HasSubstr("--test_count does not apply to kplan tables"));
  EXPECT_THAT(Error({"--test_count=1", "tables"}),
              HasSubstr("--test_count does not apply to kplan tables"));
  EXPECT_THAT(Error({"--nosuch", "tables"}),
              HasSubstr("unknown flag --nosuch"));
  EXPECT_THAT(Error({"tables", "--notest_switch"}),
              HasSubstr("--notest_switch does not apply to kplan tables"));
  EXPECT_THAT(Error({"cops", "-test_count=1"}),
              HasSubstr("unknown flag -test_count (flags take two dashes: "
                        "--test_count)"));
  EXPECT_THAT(Error({"frobnicate"}),
              HasSubstr("unknown subcommand \"frobnicate\""));
  EXPECT_THAT(Error({"--server=x"}), HasSubstr("no subcommand"));
}

TEST_F(CommandLineTest, FormatIsReadFirstAndRefusedWithItsValue) {
  EXPECT_THAT(Error({"--format=yaml", "tables"}),
              HasSubstr("--format must be text or jsonl, got \"yaml\""));
  EXPECT_FALSE(Parse({"--test_count=x", "--format=jsonl", "cops"}).ok());
  EXPECT_TRUE(Jsonl()) << "errors then print as a CliError line";
  ASSERT_TRUE(Parse({"tables", "--format=text"}).ok());
  EXPECT_FALSE(Jsonl());
}

// The common flags, before or after the subcommand, are what the
// subcommand's body gets to open its channel (client/channel.h).
TEST_F(CommandLineTest, CommonFlagsAreParsedForTheSubcommand) {
  auto parsed = Parse({"--server=h:1", "--tls_ca_file=ca.pem", "tables",
                       "--timeout_ms=250", "--tls_cert_file=c.pem",
                       "--tls_key_file=k.pem", "--tls_server_name=n"});
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->common.server, "h:1");
  EXPECT_EQ(parsed->common.timeout_ms, 250);
  EXPECT_EQ(parsed->common.tls_ca_file, "ca.pem");
  EXPECT_EQ(parsed->common.tls_cert_file, "c.pem");
  EXPECT_EQ(parsed->common.tls_key_file, "k.pem");
  EXPECT_EQ(parsed->common.tls_server_name, "n");
  parsed = Parse({"cops"});
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  EXPECT_EQ(parsed->common.server, DefaultServer());
  EXPECT_EQ(parsed->common.timeout_ms, 30000);
  EXPECT_EQ(parsed->common.tls_ca_file, "");
  EXPECT_EQ(Error({"tables", "--timeout_ms=0"}),
            "--timeout_ms must be >= 1, got 0");
}

// Run hands the subcommand's body the common flags parsed.
TEST(CommandLineRunTest, TheBodyGetsTheCommonFlags) {
  CommandLine line("kplan", "1.2.3", "A test program.", "");
  CommonFlags seen;
  std::vector<std::string> seen_args;
  line.Add("tables", "No flags of its own")
      .Runs(
          [&](const CommonFlags& common, const std::vector<std::string>& args) {
            seen = common;
            seen_args = args;
            return 7;
          });
  std::vector<std::string> args = {"kplan", "--timeout_ms=12", "tables",
                                   "--server=h:2", "x"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  EXPECT_EQ(line.Run(static_cast<int>(argv.size()), argv.data()), 7);
  EXPECT_EQ(seen.server, "h:2");
  EXPECT_EQ(seen.timeout_ms, 12);
  EXPECT_THAT(seen_args, ElementsAre("x"));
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
