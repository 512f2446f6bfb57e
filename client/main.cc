// kplan: command-line client of kplan-server.
//
//   kplan complexity [--table NAME] [--partition P] [--block N] ... SEQ...
//   kplan tables | info | health
//   kplan cops --preset eval1 --grid 10 --table kplan-b5-d12 [--mode exact]
//   kplan loadtest --streams 64 --unary_rate 1000 --duration 60s
//
// The subcommands and their flags are declared in the Add*Command functions
// (client/commands.h); `kplan SUBCOMMAND --help` lists a subcommand's flags.
#include <string>

#include "client/command_line.h"
#include "client/commands.h"
#include "client/output.h"
#include "grpc/support/log.h"

namespace {

constexpr char kDescription[] =
    "Command-line client of kplan-server: complexity-aware planning over "
    "gRPC.\nkplan SUBCOMMAND [flags] [args]; flags may come before or after "
    "the subcommand.";

constexpr char kFooter[] =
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
    "ListTablesResponse, info one GetServerInfoResponse, health one\n"
    "grpc.health.v1.HealthCheckResponse, complexity one\n"
    "kplan.v1.SequenceComplexity per sequence, loadtest one\n"
    "kplan.v1.LoadtestReport. An error is one kplan.v1.CliError line on\n"
    "stderr. --svg FILE also writes a figure.\n"
    "\n"
    "Exit status: 0 on success (also for --help, --helpfull and --version),\n"
    "also when a cops or plan search stops at its node or memory budget\n"
    "(--max_nodes, --max_memory_bytes): the sequences found are printed,\n"
    "then (text) a note on stderr names the budget; 1 when the server or the\n"
    "RPC failed (the status and message go to stderr; a deadline,\n"
    "--timeout_ms, is DEADLINE_EXCEEDED) or health is not SERVING;\n"
    "2 on bad usage: an unknown subcommand or flag, a flag the subcommand\n"
    "does not take, a flag value that does not parse or is out of range\n"
    "(the message names the flag and the value given).\n"
    "\n"
    "--server defaults to $KPLAN_SERVER if set, else localhost:50051.\n"
    "kplan SUBCOMMAND --help lists a subcommand's flags, --helpfull every\n"
    "flag.";

}  // namespace

int main(int argc, char** argv) {
  namespace client = kplan::client;
  client::CommandLine line("kplan", KPLAN_VERSION, kDescription, kFooter);
  client::AddComplexityCommand(line);
  client::AddTablesCommand(line);
  client::AddInfoCommand(line);
  client::AddHealthCommand(line);
  client::AddSolveCommand(line);
  client::AddCopsCommand(line);
  client::AddPlanCommand(line);
  client::AddScapCommand(line);
  client::AddLoadtestCommand(line);
  line.BeforeRun([](const client::CommonFlags&) {
    // In jsonl stderr carries only a CliError: gRPC's own log lines (the
    // status message has what they would say) are dropped.
    if (client::Jsonl()) gpr_set_log_function([](gpr_log_func_args*) {});
  });
  return line.Run(argc, argv);
}
