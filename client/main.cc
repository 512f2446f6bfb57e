// kplan: command-line client of kplan-server.
//
//   kplan complexity [--table NAME] [--partition P] [--block N] ... SEQ...
//   kplan tables
//   kplan health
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
  return kplan::client::UsageError("unknown subcommand \"" + command +
                                   "\"; run kplan --help");
}
