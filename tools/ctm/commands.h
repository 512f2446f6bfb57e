// The kplan-ctm subcommands. Each takes the positional arguments after the
// subcommand name, reads its options from the Abseil flags defined in
// main.cc, prints its report on stdout and returns the process exit code:
// 0 done, 1 error, 2 usage error, kExitStopped for a build stopped before
// its range was done (its checkpoint or partial table written).
#ifndef KPLAN_TOOLS_CTM_COMMANDS_H_
#define KPLAN_TOOLS_CTM_COMMANDS_H_

#include <string>
#include <vector>

#include "absl/flags/declare.h"
#include "absl/time/time.h"

ABSL_DECLARE_FLAG(int, states);
ABSL_DECLARE_FLAG(int, symbols);
ABSL_DECLARE_FLAG(bool, exhaustive);
ABSL_DECLARE_FLAG(uint64_t, samples);
ABSL_DECLARE_FLAG(uint64_t, max_steps);
ABSL_DECLARE_FLAG(int, max_length);
ABSL_DECLARE_FLAG(uint64_t, first_sample);
ABSL_DECLARE_FLAG(uint64_t, seed);
ABSL_DECLARE_FLAG(std::string, shard);
ABSL_DECLARE_FLAG(std::string, checkpoint);
ABSL_DECLARE_FLAG(absl::Duration, checkpoint_interval);
ABSL_DECLARE_FLAG(int, threads);
ABSL_DECLARE_FLAG(std::string, out);
ABSL_DECLARE_FLAG(absl::Duration, time_budget);
ABSL_DECLARE_FLAG(bool, mirror);
ABSL_DECLARE_FLAG(bool, relabel);
ABSL_DECLARE_FLAG(bool, filters);
ABSL_DECLARE_FLAG(int, alphabet);
ABSL_DECLARE_FLAG(int, bdm_sequences);
ABSL_DECLARE_FLAG(int, bdm_length);
ABSL_DECLARE_FLAG(uint64_t, bdm_seed);

namespace kplan::ctm_tool {

// EX_TEMPFAIL: run the same command again to continue.
inline constexpr int kExitStopped = 75;

int RunBuild(const std::vector<std::string>& args);
int RunMerge(const std::vector<std::string>& args);
int RunUpgrade(const std::vector<std::string>& args);
int RunCompare(const std::vector<std::string>& args);
int RunInfo(const std::vector<std::string>& args);
int RunConvert(const std::vector<std::string>& args);

}  // namespace kplan::ctm_tool

#endif  // KPLAN_TOOLS_CTM_COMMANDS_H_
