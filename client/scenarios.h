// kplan cops --scen FILE.scen: MovingAI scenario files on the command line.
// --scen_index I plans problem I (0-based, in file order) like any cops
// request; without it every problem (or --scen_range A:B, A <= i < B) runs
// in turn, one line (jsonl: one kplan.v1.ScenarioResult) per problem as the
// batch goes. The map is --map, else the file the scenario names, looked up
// relative to the .scen file's folder (as given, then by its base name).
#ifndef KPLAN_CLIENT_SCENARIOS_H_
#define KPLAN_CLIENT_SCENARIOS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/command_line.h"
#include "client/request_flags.h"
#include "core/maps/movingai.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

struct ScenarioProblem {
  int64_t index = 0;  // 0-based among the file's problems
  Scenario scenario;
  std::string map_path;
  std::string map_text;
};

// --scen, --scen_index, --scen_range.
struct ScenarioFlags {
  std::string scen, scen_range;
  std::optional<int64_t> scen_index;

  // True when --scen is given.
  bool given() const { return !scen.empty(); }
  // True when --scen_index picks a single problem.
  bool single() const { return scen_index.has_value(); }
};
void AddScenarioFlags(Command& command, ScenarioFlags* flags);

// The problems the flags select, with their maps (--map, else the ones the
// scenarios name) read and checked against the sizes the scenario gives.
// INVALID_ARGUMENT naming the flag or the file's line; --start and --goal
// are refused (the scenario gives them).
absl::StatusOr<std::vector<ScenarioProblem>> LoadScenarioProblems(
    const ScenarioFlags& flags, const AutomatonFlags& automaton);

// Sets the request's map, start and goal to the problem's (other grid
// fields, e.g. --actions, stay as the flags set them).
void ApplyScenario(const ScenarioProblem& problem, v1::CopsRequest* request);

// Runs every problem with `base` (the flags' request), on a channel and
// with deadlines as `common` says, and prints a line per problem. Exit
// status 0 if every request succeeded, 1 otherwise.
int RunScenarioBatch(const CommonFlags& common,
                     const std::vector<ScenarioProblem>& problems,
                     const v1::CopsRequest& base);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_SCENARIOS_H_
