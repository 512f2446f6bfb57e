// kplan: command-line client of kplan-server.
//
//   kplan complexity [--table NAME] [--partition P] [--block N] ... SEQ...
//   kplan tables
//   kplan health
//   kplan cops --preset eval1 --grid 10 --table ctm-b5-d12 [--mode exact]
//   kplan loadtest --streams 64 --unary_rate 1000 --duration 60s
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "client/channel.h"
#include "client/commands.h"

namespace {

constexpr char kUsage[] =
    "kplan SUBCOMMAND [flags] [args]\n"
    "\n"
    "Subcommands:\n"
    "  complexity  estimate the complexity of digit-string sequences\n"
    "              (SEQ... or --input FILE; one value per line, in order)\n"
    "  tables      list the server's CTM tables\n"
    "  health      check the server's health (exit 0 iff SERVING)\n"
    "  solve       optimal value and number of optimal sequences (DP)\n"
    "  cops        stream low-complexity optimal sequences (COPS)\n"
    "  plan        stream sequences by reward - beta * complexity\n"
    "  scap        stage-wise complexity-limited plans and values (SCAP)\n"
    "  loadtest    load a server for --duration: --streams COPS streams,\n"
    "              --unary_rate requests/s; reports throughput, latency,\n"
    "              errors, the server's RSS (--server_pid or --metrics_url)\n"
    "\n"
    "Automata: --spec FILE.json (the request in protobuf JSON), or grid\n"
    "shortcuts --preset eval1|eval2-corner|eval2-center, --grid N,\n"
    "--goal corner|center|X,Y, --actions 4|5|8|9, --horizon T.\n"
    "Output: --format text|jsonl, --svg FILE.\n"
    "\n"
    "Exit status: 0 on success, also when a cops or plan search stops at its\n"
    "node or memory budget (--max_nodes, --max_memory_bytes): the sequences\n"
    "found are printed, then a note on stderr names the budget; 1 when the\n"
    "server or the RPC failed (the status and message go to stderr; a\n"
    "deadline, --timeout_ms, is DEADLINE_EXCEEDED); 2 on bad usage.\n"
    "\n"
    "Common flags: --server HOST:PORT (default localhost:50051), "
    "--timeout_ms N.\nRun with --helpfull for every flag.";

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(kUsage);
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (positional.size() < 2) {
    std::fprintf(stderr, "%s\n", kUsage);
    return kplan::client::kExitUsage;
  }
  const std::string command = positional[1];
  const std::vector<std::string> args(positional.begin() + 2, positional.end());
  if (command == "complexity") return kplan::client::RunComplexity(args);
  if (command == "tables") return kplan::client::RunTables(args);
  if (command == "health") return kplan::client::RunHealth(args);
  if (command == "solve") return kplan::client::RunSolve(args);
  if (command == "cops") return kplan::client::RunCops(args);
  if (command == "plan") return kplan::client::RunPlan(args);
  if (command == "scap") return kplan::client::RunScap(args);
  if (command == "loadtest") return kplan::client::RunLoadtest(args);
  return kplan::client::UsageError("unknown subcommand \"" + command +
                                   "\"; run kplan --help");
}
