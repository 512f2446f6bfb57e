// The kplan CLI against a real kplan-server: output format, input order,
// errors on stderr with a non-zero exit, flag values refused with exit 2,
// help, version and kplan info; kplan-server's own --help and --version.
// (cli_jsonl_test.cc parses the --format jsonl output of every subcommand.)
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "cli_run.h"
#include "core/complexity/bdm.h"
#include "gmock/gmock.h"
#include "google/protobuf/util/json_util.h"
#include "google/protobuf/util/message_differencer.h"
#include "gtest/gtest.h"
#include "kplan/v1/cli.pb.h"
#include "support/sanitized.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

using Result = testing::CliResult;
using testing::RunCliShell;
using testing::Slurp;

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new testing::TestServer(); }
  static void TearDownTestSuite() { delete server_; }
  void SetUp() override { ASSERT_TRUE(server_->ok()); }
  std::string Server() { return "--server=" + server_->process().address(); }
  static testing::TestServer* server_;
};

testing::TestServer* CliTest::server_ = nullptr;

TEST_F(CliTest, ComplexityPrintsOneFullPrecisionValuePerLineInOrder) {
  const std::vector<std::string> seqs = {"0123012301", "0000", "3210"};
  Result r = RunCliShell(absl::StrCat(Server(),
                                      " complexity --table=syn-b4 "
                                      "--partition=recursive --block=4 ",
                                      absl::StrJoin(seqs, " ")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines =
      absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  auto local =
      BdmEstimator::Create(server_->b4(), {Partition::kRecursive, 4, 2, 1});
  for (size_t i = 0; i < seqs.size(); ++i) {
    double v;
    ASSERT_TRUE(absl::SimpleAtod(lines[i], &v));
    EXPECT_EQ(v, local->EstimateUnchecked(*ParseDigits(seqs[i], 4)))
        << "17 significant digits round-trip a double exactly";
  }
}

TEST_F(CliTest, ReadsSequencesFromInputFileOrStdin) {
  Result a = RunCliShell(Server() + " complexity --table=syn-b2 --input=-",
                         "# comment\n0101\n\n0011\n");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  Result b = RunCliShell(Server() + " complexity --table=syn-b2 0101 0011");
  EXPECT_EQ(a.out, b.out);
  // One request per sequence gives the same lines in the same order.
  Result c =
      RunCliShell(Server() + " complexity --table=syn-b2 --batch=1 0101 0011");
  EXPECT_EQ(c.out, b.out);
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 2);
}

TEST_F(CliTest, ServerErrorsGoToStderrWithNonZeroExit) {
  Result r = RunCliShell(Server() + " complexity --table=syn-b2 0102");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("INVALID_ARGUMENT"));
  EXPECT_THAT(r.err, HasSubstr("sequences[0]: symbol '2' at position 3"));
  Result block =
      RunCliShell(Server() + " complexity --table=syn-b2 --block=11 01");
  EXPECT_EQ(block.exit_code, 1);
  EXPECT_THAT(block.err, HasSubstr("estimator.block"));
}

// Bad usage exits 2 with nothing on stdout and a message on stderr that
// names the flag (or argument) at fault and the value given.
TEST_F(CliTest, UsageErrorsExitTwo) {
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {" complexity --table=syn-b2",
       "no sequences: give SEQ... or --input FILE"},
      {" complexity --partition=diagonal 01",
       "--partition must be ignore, recursive or correlated, got diagonal"},
      {" complexity --table=syn-b2 --block=x 01",
       "--block must be an integer, got \"x\""},
      {" complexity --table=syn-b2 --k=3 01",
       "--k does not apply to kplan complexity"},
      {" frobnicate", "unknown subcommand \"frobnicate\""},
  };
  for (const Case& c : cases) {
    Result r = RunCliShell(Server() + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(r.out, "") << c.args;
    EXPECT_THAT(r.err, HasSubstr("kplan: " + c.message)) << c.args;
  }
  Result none = RunCliShell("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("no subcommand"));
}

// Each subcommand's help lists its own flags (and the common ones), not
// the others'.
TEST_F(CliTest, SubcommandHelpListsItsFlags) {
  Result cops = RunCliShell("cops --help");
  EXPECT_EQ(cops.exit_code, 0) << cops.err;
  for (const char* flag :
       {"--k ", "--mode ", "--table ", "--max_nodes ", "--preset ", "--scen ",
        "--start_cell ", "--bfs_path", "--server ", "--format "}) {
    EXPECT_THAT(cops.out, HasSubstr(flag)) << flag;
  }
  EXPECT_THAT(cops.out, HasSubstr("Usage: kplan cops"));
  EXPECT_THAT(cops.out, ::testing::Not(HasSubstr("--beta")));
  EXPECT_THAT(cops.out, ::testing::Not(HasSubstr("--stage_length")));
  Result plan = RunCliShell("plan --help");
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_THAT(plan.out, HasSubstr("--beta "));
  EXPECT_THAT(plan.out, ::testing::Not(HasSubstr("--mode")));
  Result complexity = RunCliShell("complexity --help");
  EXPECT_EQ(complexity.exit_code, 0) << complexity.err;
  EXPECT_THAT(complexity.out, HasSubstr("SEQ"));
  EXPECT_THAT(complexity.out, HasSubstr("--input "));
  EXPECT_THAT(complexity.out, ::testing::Not(HasSubstr("--preset")));
  // kplan --help lists the subcommands, info among them.
  Result top = RunCliShell("--help");
  for (const char* sub : {"complexity", "tables", "info", "health", "solve",
                          "cops", "plan", "scap", "loadtest"}) {
    EXPECT_THAT(top.out, HasSubstr(absl::StrCat("\n  ", sub, " "))) << sub;
  }
}

TEST_F(CliTest, VersionIsTheProjectVersion) {
  Result r = RunCliShell("--version");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "kplan " KPLAN_VERSION "\n");
}

// kplan info prints GetServerInfo: as text, and in jsonl the response as
// the server sent it.
TEST_F(CliTest, InfoPrintsTheServersVersionTablesAndLimits) {
  v1::GetServerInfoResponse direct;
  {
    grpc::ClientContext context;
    ASSERT_TRUE(
        server_->stub()
            .GetServerInfo(&context, v1::GetServerInfoRequest(), &direct)
            .ok());
  }
  Result text = RunCliShell(Server() + " info");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("version " KPLAN_VERSION "\n"));
  EXPECT_THAT(text.out, HasSubstr("syn-b2, syn-b4"));
  EXPECT_THAT(text.out, ::testing::ContainsRegex(absl::StrCat(
                            "max_concurrent_searches +",
                            direct.limits().max_concurrent_searches(), "\n")));
  EXPECT_THAT(text.out, ::testing::ContainsRegex(absl::StrCat(
                            "max_nodes +", direct.limits().max_nodes(), "\n")));

  Result jsonl = RunCliShell(Server() + " info --format=jsonl");
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  EXPECT_EQ(std::count(jsonl.out.begin(), jsonl.out.end(), '\n'), 1);
  EXPECT_EQ(jsonl.err, "");
  // Every field, 64-bit integers as strings.
  EXPECT_THAT(jsonl.out,
              HasSubstr(absl::StrCat("\"max_nodes\":\"",
                                     direct.limits().max_nodes(), "\"")));
  v1::GetServerInfoResponse printed;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(jsonl.out, &printed, options)
          .ok())
      << jsonl.out;
  EXPECT_EQ(printed.version(), KPLAN_VERSION);
  EXPECT_TRUE(
      google::protobuf::util::MessageDifferencer::Equals(printed, direct))
      << printed.DebugString() << direct.DebugString();

  Result args = RunCliShell(Server() + " info extra");
  EXPECT_EQ(args.exit_code, 2);
  EXPECT_THAT(args.err, HasSubstr("info takes no arguments"));
}

// Without --server the address comes from $KPLAN_SERVER; --server wins.
TEST_F(CliTest, ServerDefaultsToKplanServer) {
  ASSERT_EQ(::setenv("KPLAN_SERVER", server_->process().address().c_str(), 1),
            0);
  Result health = RunCliShell("health");
  Result info = RunCliShell("info --format=jsonl");
  Result flag = RunCliShell("--server=127.0.0.1:1 --timeout_ms=2000 health");
  ::unsetenv("KPLAN_SERVER");
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(health.out, "SERVING\n");
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("\"version\":\"" KPLAN_VERSION "\""));
  EXPECT_EQ(flag.exit_code, 1) << "--server overrides $KPLAN_SERVER";
  EXPECT_THAT(flag.err, HasSubstr("UNAVAILABLE"));
  // The help says where the default comes from.
  EXPECT_THAT(RunCliShell("--help").out, HasSubstr("$KPLAN_SERVER"));
}

TEST_F(CliTest, CopsStreamsTextAndJsonLines) {
  const std::string room =
      " --preset=eval1 --grid=5 --actions=4 --table=syn-b4 --block=8 --k=3";
  Result text = RunCliShell(Server() + " cops" + room);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("#1 "));
  EXPECT_THAT(text.out, HasSubstr("stopped: FOUND_K after 3 solutions"));
  EXPECT_THAT(text.out, HasSubstr("S"));  // the room with the first path
  EXPECT_THAT(text.out, HasSubstr("G"));
  // One CopsResponse per line (cli_jsonl_test.cc parses them).
  Result jsonl = RunCliShell(Server() + " cops --format=jsonl" + room);
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  std::vector<std::string> lines =
      absl::StrSplit(jsonl.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_THAT(lines[i], HasSubstr(absl::StrCat("{\"solution\":{\"rank\":\"",
                                                 i + 1, "\"")));
    EXPECT_THAT(lines[i], HasSubstr("\"actions\":["));
    EXPECT_THAT(lines[i], HasSubstr("\"states\":[0,"));
  }
  EXPECT_THAT(lines[3], HasSubstr("\"stop_reason\":\"STOP_REASON_FOUND_K\""));
  const std::string svg = ::testing::TempDir() + "/kplan-cops-test.svg";
  Result fig = RunCliShell(Server() + " cops --svg=" + svg + room);
  ASSERT_EQ(fig.exit_code, 0) << fig.err;
  EXPECT_THAT(Slurp(svg), HasSubstr("<polyline"));
  std::remove(svg.c_str());
}

// A search that stops at its node budget has ended normally: the sequences
// are printed, a note on stderr names the budget, and the exit status is 0.
TEST_F(CliTest, BudgetStopPrintsTheResultsAndANoteAndExitsZero) {
  const std::string room =
      " --preset=eval1 --grid=12 --actions=4 --table=syn-b4 --block=8 "
      "--k=100000 --max_nodes=200000";
  Result text = RunCliShell(Server() + " cops" + room);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("#1 "));
  EXPECT_THAT(text.out, HasSubstr("stopped: NODE_LIMIT after "));
  EXPECT_THAT(text.err, HasSubstr("node budget"));
  EXPECT_THAT(text.err, HasSubstr("--max_nodes"));
  EXPECT_THAT(text.err, HasSubstr("which are valid results"));
  EXPECT_THAT(text.err, ::testing::Not(HasSubstr("RESOURCE_EXHAUSTED")));

  Result jsonl = RunCliShell(Server() + " cops --format=jsonl" + room);
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  std::vector<std::string> lines =
      absl::StrSplit(jsonl.out, '\n', absl::SkipEmpty());
  ASSERT_GE(lines.size(), 2u);
  EXPECT_THAT(lines[0], HasSubstr("{\"solution\":{\"rank\":\"1\","));
  EXPECT_THAT(lines.back(),
              HasSubstr("\"stop_reason\":\"STOP_REASON_NODE_LIMIT\""));
  // In jsonl the summary's stop_reason says it; stderr stays empty.
  EXPECT_EQ(jsonl.err, "");

  Result memory = RunCliShell(Server() +
                              " cops --preset=eval1 --grid=12 --actions=4 "
                              "--table=syn-b4 --block=8 --k=100000 "
                              "--max_memory_bytes=16777216");
  ASSERT_EQ(memory.exit_code, 0) << memory.err;
  EXPECT_THAT(memory.out, HasSubstr("stopped: MEMORY_LIMIT after "));
  EXPECT_THAT(memory.err, HasSubstr("memory budget"));
  EXPECT_THAT(memory.err, HasSubstr("--max_memory_bytes"));
}

// The summary line carries the automaton's names once; solutions carry
// them only with --action_names (include_action_names).
TEST_F(CliTest, JsonLinesCarryActionNames) {
  const std::string plan =
      " plan --format=jsonl --preset=eval1 --grid=5 --actions=4 "
      "--table=syn-b4 --block=8 --beta=0.02 --k=2";
  Result r = RunCliShell(Server() + plan);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines =
      absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_THAT(lines[i], HasSubstr("\"action_names\":[]"));
  }
  EXPECT_THAT(lines[2], HasSubstr("\"action_names\":[\"right\",\"down\","
                                  "\"left\",\"up\"]"));
  Result named = RunCliShell(Server() + plan + " --action_names");
  ASSERT_EQ(named.exit_code, 0) << named.err;
  lines = absl::StrSplit(named.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_THAT(lines[i], ::testing::ContainsRegex(
                              "\"action_names\":\\[\"(right|down)\""));
  }
}

TEST_F(CliTest, HelpDocumentsTheExitStatusAndExitsZero) {
  Result r = RunCliShell("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Exit status: 0 on success"));
  EXPECT_THAT(r.out, HasSubstr("node or memory budget"));
  EXPECT_THAT(r.out, HasSubstr("2 on bad usage"));
  EXPECT_THAT(r.out, HasSubstr("kplan.v1.CliError"));
  Result full = RunCliShell("--helpfull");
  EXPECT_EQ(full.exit_code, 0) << full.err;
  EXPECT_THAT(full.out, HasSubstr("--max_nodes"));
  EXPECT_THAT(full.out, HasSubstr("--start_cell"));
}

TEST_F(CliTest, InvalidSpecIsReportedWithTheField) {
  Result r =
      RunCliShell(Server() +
                  " cops --preset=eval1 --grid=5 --actions=4 --table=syn-b4 "
                  "--block=8 --goal=9,9");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("automaton.grid.goals[0]"));
}

TEST_F(CliTest, TablesAndHealth) {
  Result tables = RunCliShell(Server() + " tables");
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  EXPECT_THAT(tables.out, HasSubstr("syn-b2"));
  EXPECT_THAT(tables.out, HasSubstr("syn-b4"));
  Result health = RunCliShell(Server() + " health");
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(health.out, "SERVING\n");
}

TEST_F(CliTest, LoadtestReportsThroughputLatencyAndServerRss) {
  Result r = RunCliShell(absl::StrCat(
      Server(),
      " loadtest --preset eval1 --grid 6 --actions 4 --table syn-b4 "
      "--block 8 --k 5 --streams 2 --unary_rate 50 --duration 5s "
      "--format jsonl --metrics_url 127.0.0.1:",
      server_->process().metrics_port()));
  v1::LoadtestReport report;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(r.out, &report, options).ok())
      << r.out << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_EQ(report.errors(), 0) << r.out;
  for (const char* kind : {"cops", "cops_first_result", "estimate", "solve"}) {
    ASSERT_TRUE(report.kinds().contains(kind)) << kind << ": " << r.out;
    EXPECT_GT(report.kinds().at(kind).ok(), 0) << kind;
    EXPECT_TRUE(report.kinds().at(kind).errors().empty()) << kind;
  }
  // One RSS sample a second from the server's gauge, then a verdict.
  ASSERT_TRUE(report.has_rss()) << r.out;
  EXPECT_THAT(report.rss().source(),
              ::testing::StartsWith("http://127.0.0.1:"));
  EXPECT_GE(report.rss().bytes_size(), 2);
  for (double b : report.rss().bytes()) EXPECT_GT(b, 0);
  // Under ASan or TSan, RSS also holds the allocator's quarantine, which
  // fills up during a short run: the verdict (and with it the exit status)
  // only means something in a plain build.
  if (!testing::kSanitized) {
    EXPECT_EQ(report.rss().verdict(), v1::LOADTEST_RSS_VERDICT_FLAT) << r.out;
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  Result text = RunCliShell(Server() + " loadtest --format xml");
  EXPECT_EQ(text.exit_code, 2);
  EXPECT_THAT(text.err,
              HasSubstr("--format must be text or jsonl, got \"xml\""));
}

// Every rejected flag value is bad usage (exit 2) and the message shows the
// flag and the value as given. Checked before any connection: --server
// points where nothing listens, so a value let through would exit 1.
TEST(CliFlagsTest, RejectedValuesExitTwoAndEchoTheValue) {
  const std::string none = "--server=127.0.0.1:1 --timeout_ms=2000 ";
  const std::string room = " --preset=eval1 --grid=4 --actions=4 --table=t";
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"plan --beta=abc" + room, "--beta must be a number, got \"abc\""},
      {"plan --beta=-1" + room, "--beta must be finite and >= 0, got -1"},
      {"plan --beta=nan" + room, "--beta must be finite and >= 0, got nan"},
      {"plan --beta=inf" + room, "--beta must be finite and >= 0, got inf"},
      {"cops --nosuch" + room, "unknown flag --nosuch"},
      {"cops --k=0" + room, "--k must be >= 1, got 0"},
      {"cops --k=" + room, "--k must be an integer, got an empty value"},
      {"cops --k=1.5" + room, "--k must be an integer, got \"1.5\""},
      {"cops --max_nodes=-3" + room, "--max_nodes must be >= 1, got -3"},
      {"cops --max_memory_bytes=0" + room,
       "--max_memory_bytes must be >= 1, got 0"},
      {"cops --progress_interval_ms=0" + room,
       "--progress_interval_ms must be >= 1, got 0"},
      {"cops --start_state=-2" + room, "--start_state must be >= 0, got -2"},
      {"cops --start_cell=1" + room, "--start_cell takes cells X,Y"},
      {"cops --start_state=1 --start_cell=1,1" + room,
       "give --start_state or --start_cell, not both"},
      {"cops --mode=fast" + room, "--mode must be paper or exact, got fast"},
      {"solve --preset=eval1 --grid=-5", "--grid must be >= 1, got -5"},
      {"solve --preset=eval1 --width=0", "--width must be >= 1, got 0"},
      {"solve --preset=eval1 --height=-1", "--height must be >= 1, got -1"},
      {"solve --preset=eval1 --horizon=-1", "--horizon must be >= 0, got -1"},
      {"solve --preset=eval1 --actions=6",
       "--actions must be 4, 5, 8 or 9, got 6"},
      {"solve --preset=eval9",
       "--preset must be eval1, eval2-corner or "
       "eval2-center, got eval9"},
      {"solve --preset=eval1 --goal=far", "--goal takes cells X,Y"},
      {"cops --block=0" + room, "--block must be >= 1, got 0"},
      {"cops --min_length=0" + room, "--min_length must be >= 1, got 0"},
      {"cops --shift=-1" + room, "--shift must be >= 1, got -1"},
      {"scap --limits=10 --margin=-1" + room,
       "--margin must be finite and >= 0, got -1"},
      {"scap --limits=10 --method=search --margin=-1" + room,
       "--margin must be finite and >= 0, got -1"},
      {"scap --margin=1" + room, "--method and --margin set hard limits"},
      {"scap --limits=10 --stage_length=0" + room,
       "--stage_length must be >= 1, got 0"},
      {"scap --limits=1,x" + room, "--limits must be numbers"},
      {"scap --limits=1 --starts=1,1;x" + room, "--starts takes cells X,Y"},
      {"complexity --batch=0 01", "--batch must be >= 1, got 0"},
      {"--timeout_ms=0 tables", "--timeout_ms must be >= 1"},
      {"--format=yaml tables", "--format must be text or jsonl, got \"yaml\""},
      {"--values=maybe solve", "--values must be true or false"},
      {"--novalues=1 solve", "--novalues takes no value"},
      {"--noserver tables", "unknown flag --noserver"},
      {"--flagfile=/dev/null tables", "unknown flag --flagfile"},
      {"loadtest --streams=-1", "--streams must be >= 0, got -1"},
      {"loadtest --unary_rate=-5",
       "--unary_rate must be finite and >= 0, got -5"},
      {"loadtest --duration=0s", "--duration must be finite and > 0, got 0s"},
      {"loadtest --duration=soon", "--duration must be a duration"},
      {"loadtest --server_pid=0", "--server_pid must be >= 1, got 0"},
      {"tables --k=5", "--k does not apply to kplan tables"},
      {"health --svg=x.svg", "--svg does not apply to kplan health"},
      {"solve --preset=eval1 --table=t",
       "--table does not apply to kplan solve"},
      {"complexity --values 01", "--values does not apply to kplan complexity"},
      {"scap --k=3" + room, "--k does not apply to kplan scap"},
      {"cops --beta=1" + room, "--beta does not apply to kplan cops"},
      {"plan --mode=exact" + room, "--mode does not apply to kplan plan"},
      {"frobnicate --k=0", "unknown subcommand \"frobnicate\""},
      {"", "no subcommand"},
  };
  for (const Case& c : cases) {
    // Quoted for the shell (the cases hold no single quote).
    std::string quoted;
    for (absl::string_view arg :
         absl::StrSplit(c.args, ' ', absl::SkipEmpty())) {
      absl::StrAppend(&quoted, " '", arg, "'");
    }
    Result r = RunCliShell(none + quoted);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
    EXPECT_EQ(r.out, "") << c.args;
  }
}

TEST(CliFlagsTest, HelpExitsZeroAndServerErrorsExitOne) {
  EXPECT_EQ(RunCliShell("--help").exit_code, 0);
  EXPECT_EQ(RunCliShell("--helpfull").exit_code, 0);
  EXPECT_EQ(RunCliShell("cops --help").exit_code, 0);
  Result r = RunCliShell(
      "--server=127.0.0.1:1 --timeout_ms=2000 solve "
      "--preset=eval1 --grid=4");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("kplan: UNAVAILABLE: "));
}

// kplan-server's own usage flags: --help lists its flags and exits 0,
// --helpfull shows no build paths, --version the project version.
TEST(ServerFlagsTest, HelpExitsZeroListingTheFlagsAndVersionIsTheProjects) {
  Result help = testing::RunShell(KPLAN_SERVER_BINARY, "--help");
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_THAT(help.out, HasSubstr("Flags from server/main.cc:"));
  for (const char* flag :
       {"--port ", "--ctm_dir ", "--max_concurrent_searches ",
        "--tls_cert_file ", "--drain_seconds "}) {
    EXPECT_THAT(help.out, HasSubstr(flag)) << flag;
  }
  EXPECT_THAT(help.out, ::testing::Not(HasSubstr("No flags matched")));
  EXPECT_THAT(help.out, ::testing::Not(HasSubstr("--flagfile")))
      << "Abseil's own flags are for --helpfull";

  Result full = testing::RunShell(KPLAN_SERVER_BINARY, "--helpfull");
  EXPECT_EQ(full.exit_code, 0) << full.err;
  EXPECT_THAT(full.out, HasSubstr("--flagfile"));
  EXPECT_THAT(full.out, HasSubstr("--max_nodes "));
  EXPECT_THAT(full.out,
              ::testing::Not(::testing::ContainsRegex("Flags from (/|\\.)")))
      << "file names are from the source root";
  EXPECT_THAT(full.out, ::testing::Not(HasSubstr(KPLAN_SOURCE_DIR)));

  Result version = testing::RunShell(KPLAN_SERVER_BINARY, "--version");
  EXPECT_EQ(version.exit_code, 0) << version.err;
  EXPECT_EQ(version.out, "kplan-server " KPLAN_VERSION "\n");
}

TEST(CliNoServerTest, UnreachableServerIsUnavailable) {
  // Port 1 on loopback: nothing listens there.
  Result r = RunCliShell("--server=127.0.0.1:1 --timeout_ms=2000 health");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("UNAVAILABLE"));
}

}  // namespace
}  // namespace kplan
