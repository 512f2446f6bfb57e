// kplan-ctm: computes CTM tables from small Turing machines and works with
// table files.
//
//   kplan-ctm build --states N --symbols M (--exhaustive | --samples K)
//       [--first_sample B] [--seed X] [--shard I/N] [--max_steps S]
//       [--max_length L] [--threads T] [--time_budget 30m]
//       [--checkpoint FILE [--checkpoint_interval 5m]] --out FILE(.kctm|.tsv)
//   kplan-ctm merge A B ... --out C   sums counts of disjoint samples
//   kplan-ctm upgrade OLD --out NEW   version-1 sampled table -> counts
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
ABSL_FLAG(uint64_t, first_sample, 0,
          "build: index of the first sampled machine (a multiple of 65536): "
          "the run covers machines [first_sample, first_sample + samples)");
ABSL_FLAG(uint64_t, seed, 1, "build: random seed of a sampled run");
ABSL_FLAG(std::string, shard, "",
          "build: I/N builds the I-th (0-based) of N contiguous parts of the "
          "sample; the N parts merged equal the whole run");
ABSL_FLAG(std::string, checkpoint, "",
          "build: counts file written every --checkpoint_interval and when "
          "stopped; if it exists, the build continues from it");
ABSL_FLAG(absl::Duration, checkpoint_interval, absl::Minutes(5),
          "build: how often to write --checkpoint");
ABSL_FLAG(int, threads, 0, "build: worker threads (0: all cores)");
ABSL_FLAG(std::string, out, "",
          "build/merge/upgrade: output table (.kctm keeps the counts, .tsv "
          "the values)");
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

ABSL_FLAG(int, bdm_sequences, 1000,
          "compare: random sequences whose BDM the two tables give");
ABSL_FLAG(int, bdm_length, 300, "compare: their lengths are 1..this");
ABSL_FLAG(uint64_t, bdm_seed, 1, "compare: seed of the random sequences");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "computes and inspects CTM tables.\n"
      "  kplan-ctm build --states N --symbols M (--exhaustive | --samples K) "
      "[--max_steps S] [--max_length L] [--seed X] [--threads T] "
      "[--first_sample B] [--shard I/N] [--time_budget D] [--checkpoint FILE "
      "[--checkpoint_interval D]] --out FILE\n"
      "  kplan-ctm merge A B ... --out C\n"
      "  kplan-ctm upgrade OLD --out NEW\n"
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
  if (command == "merge") return kplan::ctm_tool::RunMerge(args);
  if (command == "upgrade") return kplan::ctm_tool::RunUpgrade(args);
  if (command == "compare") return kplan::ctm_tool::RunCompare(args);
  if (command == "info") return kplan::ctm_tool::RunInfo(args);
  if (command == "convert") return kplan::ctm_tool::RunConvert(args);
  std::fprintf(stderr, "unknown command %s\n%s\n", command.c_str(),
               absl::ProgramUsageMessage().data());
  return 2;
}
