// The kplan CLI against a real kplan-server: output format, input order,
// errors on stderr with a non-zero exit.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/complexity/bdm.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/sanitized.h"
#include "test_server.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

struct Result {
  int exit_code;
  std::string out, err;
};

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs the kplan binary with `args` (shell-quoted by the caller).
Result RunCli(const std::string& args, const std::string& stdin_text = "") {
  // Unique names: ctest runs the tests of this file in parallel processes.
  static int counter = 0;
  const std::string base = absl::StrCat(::testing::TempDir(), "/kplan-cli-",
                                        ::getpid(), "-", counter++);
  const std::string in = base + ".in", out = base + ".out", err = base + ".err";
  std::ofstream(in) << stdin_text;
  const std::string cmd = absl::StrCat(KPLAN_CLI_BINARY, " ", args, " <", in,
                                       " >", out, " 2>", err);
  const int status = std::system(cmd.c_str());
  Result result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out),
                Slurp(err)};
  for (const std::string& f : {in, out, err}) std::remove(f.c_str());
  return result;
}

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
  Result r = RunCli(absl::StrCat(Server(),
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
  Result a = RunCli(Server() + " complexity --table=syn-b2 --input=-",
                    "# comment\n0101\n\n0011\n");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  Result b = RunCli(Server() + " complexity --table=syn-b2 0101 0011");
  EXPECT_EQ(a.out, b.out);
  // One request per sequence gives the same lines in the same order.
  Result c =
      RunCli(Server() + " complexity --table=syn-b2 --batch=1 0101 0011");
  EXPECT_EQ(c.out, b.out);
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 2);
}

TEST_F(CliTest, ServerErrorsGoToStderrWithNonZeroExit) {
  Result r = RunCli(Server() + " complexity --table=syn-b2 0102");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty());
  EXPECT_THAT(r.err, HasSubstr("INVALID_ARGUMENT"));
  EXPECT_THAT(r.err, HasSubstr("sequences[0]: symbol '2' at position 3"));
  Result block = RunCli(Server() + " complexity --table=syn-b2 --block=11 01");
  EXPECT_EQ(block.exit_code, 1);
  EXPECT_THAT(block.err, HasSubstr("estimator.block"));
}

TEST_F(CliTest, UsageErrorsExitTwo) {
  EXPECT_EQ(RunCli(Server() + " complexity --table=syn-b2").exit_code, 2);
  EXPECT_EQ(RunCli(Server() + " complexity --partition=diagonal 01").exit_code,
            2);
  EXPECT_EQ(RunCli(Server() + " frobnicate").exit_code, 2);
  EXPECT_EQ(RunCli("").exit_code, 2);
}

TEST_F(CliTest, CopsStreamsTextAndJsonLines) {
  const std::string room =
      " --preset=eval1 --grid=5 --actions=4 --table=syn-b4 --block=8 --k=3";
  Result text = RunCli(Server() + " cops" + room);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("#1 "));
  EXPECT_THAT(text.out, HasSubstr("stopped: FOUND_K after 3 solutions"));
  EXPECT_THAT(text.out, HasSubstr("S"));  // the room with the first path
  EXPECT_THAT(text.out, HasSubstr("G"));
  Result jsonl = RunCli(Server() + " cops --format=jsonl" + room);
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  std::vector<std::string> lines =
      absl::StrSplit(jsonl.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_THAT(lines[i], HasSubstr(absl::StrCat("{\"rank\":", i + 1)));
    EXPECT_THAT(lines[i], HasSubstr("\"actions\":[\""));
    EXPECT_THAT(lines[i], HasSubstr("\"states\":[0,"));
  }
  EXPECT_THAT(lines[3], HasSubstr("\"stop_reason\":\"FOUND_K\""));
  const std::string svg = ::testing::TempDir() + "/kplan-cops-test.svg";
  Result fig = RunCli(Server() + " cops --svg=" + svg + room);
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
  Result text = RunCli(Server() + " cops" + room);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("#1 "));
  EXPECT_THAT(text.out, HasSubstr("stopped: NODE_LIMIT after "));
  EXPECT_THAT(text.err, HasSubstr("node budget"));
  EXPECT_THAT(text.err, HasSubstr("--max_nodes"));
  EXPECT_THAT(text.err, HasSubstr("which are valid results"));
  EXPECT_THAT(text.err, ::testing::Not(HasSubstr("RESOURCE_EXHAUSTED")));

  Result jsonl = RunCli(Server() + " cops --format=jsonl" + room);
  ASSERT_EQ(jsonl.exit_code, 0) << jsonl.err;
  std::vector<std::string> lines =
      absl::StrSplit(jsonl.out, '\n', absl::SkipEmpty());
  ASSERT_GE(lines.size(), 2u);
  EXPECT_THAT(lines[0], HasSubstr("{\"rank\":1,"));
  EXPECT_THAT(lines.back(), HasSubstr("\"stop_reason\":\"NODE_LIMIT\""));
  EXPECT_THAT(jsonl.err, HasSubstr("node budget"));

  Result memory = RunCli(Server() +
                         " cops --preset=eval1 --grid=12 --actions=4 "
                         "--table=syn-b4 --block=8 --k=100000 "
                         "--max_memory_bytes=16777216");
  ASSERT_EQ(memory.exit_code, 0) << memory.err;
  EXPECT_THAT(memory.out, HasSubstr("stopped: MEMORY_LIMIT after "));
  EXPECT_THAT(memory.err, HasSubstr("memory budget"));
  EXPECT_THAT(memory.err, HasSubstr("--max_memory_bytes"));
}

// Solutions are printed with their action names in jsonl (the CLI asks for
// them), and the summary line carries the automaton's names once.
TEST_F(CliTest, JsonLinesCarryActionNames) {
  Result r = RunCli(Server() +
                    " plan --format=jsonl --preset=eval1 --grid=5 --actions=4 "
                    "--table=syn-b4 --block=8 --beta=0.02 --k=2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines =
      absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_THAT(lines[i],
                ::testing::ContainsRegex("\"actions\":\\[\"(right|down)\""));
  }
  EXPECT_THAT(lines[2], HasSubstr("\"action_names\":[\"right\",\"down\","
                                  "\"left\",\"up\"]"));
}

TEST_F(CliTest, HelpDocumentsTheExitStatus) {
  Result r = RunCli("--help");
  EXPECT_THAT(r.out + r.err, HasSubstr("Exit status: 0 on success"));
  EXPECT_THAT(r.out + r.err, HasSubstr("node or memory budget"));
}

TEST_F(CliTest, InvalidSpecIsReportedWithTheField) {
  Result r = RunCli(Server() +
                    " cops --preset=eval1 --grid=5 --actions=4 --table=syn-b4 "
                    "--block=8 --goal=9,9");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("automaton.grid.goals[0]"));
}

TEST_F(CliTest, TablesAndHealth) {
  Result tables = RunCli(Server() + " tables");
  ASSERT_EQ(tables.exit_code, 0) << tables.err;
  EXPECT_THAT(tables.out, HasSubstr("syn-b2"));
  EXPECT_THAT(tables.out, HasSubstr("syn-b4"));
  Result health = RunCli(Server() + " health");
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(health.out, "SERVING\n");
}

TEST_F(CliTest, LoadtestReportsThroughputLatencyAndServerRss) {
  Result r = RunCli(absl::StrCat(
      Server(),
      " loadtest --preset eval1 --grid 6 --actions 4 --table syn-b4 "
      "--block 8 --k 5 --streams 2 --unary_rate 50 --duration 5s "
      "--format json --metrics_url 127.0.0.1:",
      server_->process().metrics_port()));
  EXPECT_THAT(r.out, HasSubstr("\"errors\":0,")) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"cops\":{\"ok\":"));
  EXPECT_THAT(r.out, HasSubstr("\"estimate\":{\"ok\":"));
  EXPECT_THAT(r.out, HasSubstr("\"solve\":{\"ok\":"));
  // One RSS sample a second from the server's gauge, then a verdict.
  EXPECT_THAT(r.out, HasSubstr("\"rss\":{\"source\":\"http://127.0.0.1:"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\"bytes\":\\[[0-9]+,"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("\"verdict\":\"[a-z]+\""));
  // Under ASan or TSan, RSS also holds the allocator's quarantine, which
  // fills up during a short run: the verdict (and with it the exit status)
  // only means something in a plain build.
  if (!testing::kSanitized) {
    EXPECT_THAT(r.out, HasSubstr("\"verdict\":\"flat\"")) << r.out;
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  Result bad = RunCli(Server() + " loadtest --format xml");
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(CliNoServerTest, UnreachableServerIsUnavailable) {
  // Port 1 on loopback: nothing listens there.
  Result r = RunCli("--server=127.0.0.1:1 --timeout_ms=2000 health");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("UNAVAILABLE"));
}

}  // namespace
}  // namespace kplan
