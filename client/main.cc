// kplan: command-line client of kplan-server.
//
//   kplan complexity [--table NAME] [--partition P] [--block N] ... SEQ...
//   kplan tables
//   kplan health
//   kplan cops --preset eval1 --grid 10 --table kplan-b5-d12 [--mode exact]
//   kplan loadtest --streams 64 --unary_rate 1000 --duration 60s
#include <algorithm>
#include <cstdio>
#include <initializer_list>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/internal/usage.h"
#include "absl/flags/usage.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "client/channel.h"
#include "client/command_line.h"
#include "client/commands.h"
#include "client/output.h"
#include "grpc/support/log.h"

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
    "--goal corner|center|X,Y, --start X,Y, --actions 4|5|8|9, --horizon T;\n"
    "a MovingAI map: --map FILE.map --start X,Y --goal X,Y (the horizon\n"
    "defaults to a shortest path's), or --scen FILE.scen [--scen_index I]\n"
    "(cops: without an index, every problem, one line each; docs/maps.md);\n"
    "--start_cell X,Y (solve, cops, plan) and --starts 'X,Y;X,Y' (scap)\n"
    "pick start cells.\n"
    "\n"
    "Output: --format text (for people) or --format jsonl (for scripts):\n"
    "every stdout line is one protobuf message in the JSON mapping, with the\n"
    ".proto field names and every field; 64-bit integers are strings,\n"
    "non-finite doubles \"Infinity\", \"-Infinity\" or \"NaN\". cops and plan\n"
    "print each CopsResponse/PlanResponse as received, scap each\n"
    "ScapResponse, solve one SolveOptimalResponse, tables one\n"
    "ListTablesResponse, health one grpc.health.v1.HealthCheckResponse,\n"
    "complexity one kplan.v1.SequenceComplexity per sequence, loadtest one\n"
    "kplan.v1.LoadtestReport. An error is one kplan.v1.CliError line on\n"
    "stderr. --svg FILE also writes a figure.\n"
    "\n"
    "Exit status: 0 on success (also for --help and --helpfull), also when a\n"
    "cops or plan search stops at its node or memory budget (--max_nodes,\n"
    "--max_memory_bytes): the sequences found are printed, then (text) a\n"
    "note on stderr names the budget; 1 when the server or the RPC failed\n"
    "(the status and message go to stderr; a deadline, --timeout_ms, is\n"
    "DEADLINE_EXCEEDED) or health is not SERVING; 2 on bad usage: an unknown\n"
    "subcommand or flag, a flag the subcommand does not take, a flag value\n"
    "that does not parse or is out of range (the message names the flag and\n"
    "the value given).\n"
    "\n"
    "Common flags: --server HOST:PORT (default localhost:50051), "
    "--timeout_ms N.\nRun with --helpfull for every flag.";

using Flags = std::vector<absl::string_view>;

Flags Join(std::initializer_list<Flags> parts) {
  Flags out;
  for (const Flags& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// The flags every subcommand takes, and those of each subcommand: a flag
// given to a subcommand that would ignore it is bad usage.
const Flags kCommon = {"server",         "timeout_ms",    "format",
                       "tls_ca_file",    "tls_cert_file", "tls_key_file",
                       "tls_server_name"};
const Flags kEstimator = {"estimator", "table",      "partition",
                          "block",     "min_length", "shift"};
const Flags kAutomaton = {"spec",      "preset",  "grid", "width",
                          "height",    "actions", "goal", "start",
                          "obstacles", "horizon", "map"};
const Flags kBudget = {"max_nodes", "max_memory_bytes"};
const Flags kStart = {"start_state", "start_cell"};

Flags FlagsOf(const std::string& command) {
  if (command == "complexity") {
    return Join({kEstimator, {"input", "batch", "blocks"}});
  }
  if (command == "solve") return Join({kAutomaton, kStart, {"values", "svg"}});
  if (command == "cops" || command == "plan") {
    return Join({kAutomaton,
                 kEstimator,
                 kBudget,
                 kStart,
                 {"k", "progress_interval_ms", "action_names", "svg"},
                 command == "cops" ? Flags{"mode", "bfs_path", "scen",
                                           "scen_index", "scen_range"}
                                   : Flags{"beta"}});
  }
  if (command == "scap") {
    return Join({kAutomaton,
                 kEstimator,
                 kBudget,
                 {"stage_length", "limits", "betas", "method", "margin",
                  "starts", "values", "action_names", "svg"}});
  }
  if (command == "loadtest") {
    return Join({kAutomaton,
                 kEstimator,
                 kBudget,
                 {"k", "mode", "streams", "unary_rate", "duration",
                  "server_pid", "metrics_url"}});
  }
  return {};  // tables, health
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(kUsage);
  absl::StatusOr<std::vector<std::string>> positional =
      kplan::client::ParseCommandLine(argc, argv);
  if (!positional.ok()) {
    return kplan::client::UsageError(
        std::string(positional.status().message()));
  }
  if (absl::Status s = kplan::client::CheckFormat(); !s.ok()) {
    return kplan::client::UsageError(std::string(s.message()));
  }
  // In jsonl stderr carries only a CliError: gRPC's own log lines (the
  // status message has what they would say) are dropped.
  if (kplan::client::Jsonl()) gpr_set_log_function([](gpr_log_func_args*) {});
  // --help, --helpfull, --version ...: printed on stdout, exit 0.
  if (absl::flags_internal::HandleUsageFlags(std::cout, kUsage) != -1) {
    std::cout.flush();
    return kplan::client::kExitOk;
  }
  if (positional->empty()) {
    if (!kplan::client::Jsonl()) std::fprintf(stderr, "%s\n\n", kUsage);
    return kplan::client::UsageError(
        "no subcommand: kplan SUBCOMMAND [flags] [args]; run kplan --help");
  }
  if (absl::Status s = kplan::client::CheckChannelFlags(); !s.ok()) {
    return kplan::client::UsageError(std::string(s.message()));
  }
  const std::string command = (*positional)[0];
  const std::vector<std::string> known = {"complexity", "tables",  "health",
                                          "solve",      "cops",    "plan",
                                          "scap",       "loadtest"};
  if (std::find(known.begin(), known.end(), command) == known.end()) {
    return kplan::client::UsageError(absl::StrCat("unknown subcommand \"",
                                                  absl::CHexEscape(command),
                                                  "\"; run kplan --help"));
  }
  if (absl::Status s =
          kplan::client::CheckFlagsApply(command, kCommon, FlagsOf(command));
      !s.ok()) {
    return kplan::client::UsageError(std::string(s.message()));
  }
  const std::vector<std::string> args(positional->begin() + 1,
                                      positional->end());
  if (command == "complexity") return kplan::client::RunComplexity(args);
  if (command == "tables") return kplan::client::RunTables(args);
  if (command == "health") return kplan::client::RunHealth(args);
  if (command == "solve") return kplan::client::RunSolve(args);
  if (command == "cops") return kplan::client::RunCops(args);
  if (command == "plan") return kplan::client::RunPlan(args);
  if (command == "scap") return kplan::client::RunScap(args);
  return kplan::client::RunLoadtest(args);
}
