// kplan-ctm: computes CTM tables from small Turing machines and works with
// table files.
//
//   kplan-ctm build --states N --symbols M (--exhaustive | --samples K)
//       [--max_steps S] [--max_length L] [--seed X] [--threads T]
//       [--time_budget 30m] --out FILE(.kctm|.tsv)
//   kplan-ctm compare A B      Spearman / mean |diff| per length, coverage
//   kplan-ctm info FILE        provenance and coverage of a table
//   kplan-ctm convert IN OUT   TSV <-> binary (format from OUT's extension)
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "tools/ctm/commands.h"

ABSL_FLAG(int, states, 0, "build: number of states n (1..8)");
ABSL_FLAG(int, symbols, 0, "build: number of symbols m (2..9)");
ABSL_FLAG(bool, exhaustive, false, "build: enumerate every machine");
ABSL_FLAG(uint64_t, samples, 0, "build: number of machines to sample");
ABSL_FLAG(uint64_t, max_steps, 0,
          "build: step limit (0: busy-beaver value where known, else 2000)");
ABSL_FLAG(int, max_length, 12, "build: longest output string recorded");
ABSL_FLAG(uint64_t, seed, 1, "build: random seed of a sampled run");
ABSL_FLAG(int, threads, 0, "build: worker threads (0: all cores)");
ABSL_FLAG(std::string, out, "", "build: output table (.kctm or .tsv)");
ABSL_FLAG(absl::Duration, time_budget, absl::InfiniteDuration(),
          "build: stop after this long with a valid partial table");
ABSL_FLAG(bool, mirror, true,
          "build: use the L/R mirror symmetry (exact; off only to validate)");
ABSL_FLAG(bool, relabel, true,
          "build: use state/symbol relabeling (exact; off only to validate)");
ABSL_FLAG(bool, filters, true,
          "build: stop provably non-halting runs early (exact)");
ABSL_FLAG(int, alphabet, 0,
          "compare/info/convert: alphabet of TSV inputs (0: from the name)");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "computes and inspects CTM tables.\n"
      "  kplan-ctm build --states N --symbols M (--exhaustive | --samples K) "
      "[--max_steps S] [--max_length L] [--seed X] [--threads T] "
      "[--time_budget D] --out FILE\n"
      "  kplan-ctm compare A B\n"
      "  kplan-ctm info FILE\n"
      "  kplan-ctm convert IN OUT");
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (positional.size() < 2) {
    std::fprintf(stderr, "%s\n", absl::ProgramUsageMessage().data());
    return 2;
  }
  const std::string command = positional[1];
  std::vector<std::string> args(positional.begin() + 2, positional.end());
  if (command == "build") return kplan::ctm_tool::RunBuild(args);
  if (command == "compare") return kplan::ctm_tool::RunCompare(args);
  if (command == "info") return kplan::ctm_tool::RunInfo(args);
  if (command == "convert") return kplan::ctm_tool::RunConvert(args);
  std::fprintf(stderr, "unknown command %s\n%s\n", command.c_str(),
               absl::ProgramUsageMessage().data());
  return 2;
}
