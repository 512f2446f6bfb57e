#include "client/scenarios.h"

#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/channel.h"
#include "client/output.h"
#include "client/render.h"
#include "client/request_flags.h"
#include "core/maps/grid_paths.h"
#include "core/util/read_file.h"
#include "kplan/v1/cli.pb.h"
#include "kplan/v1/planner.grpc.pb.h"
#include "proto/cell_mapping.h"

namespace kplan::client {
namespace {

// [begin, end) from --scen_index / --scen_range over `count` problems.
absl::StatusOr<std::pair<int64_t, int64_t>> SelectedRange(
    const ScenarioFlags& flags, int64_t count) {
  const std::optional<int64_t> index = flags.scen_index;
  const std::string& range = flags.scen_range;
  if (index.has_value() && !range.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("give --scen_index or --scen_range, not both (got ",
                     *index, " and ", range, ")"));
  }
  if (index.has_value()) {
    if (*index < 0 || *index >= count) {
      return absl::InvalidArgumentError(
          absl::StrFormat("--scen_index must be in [0, %d) for this file, got "
                          "%d",
                          count, *index));
    }
    return std::pair{*index, *index + 1};
  }
  int64_t begin = 0, end = count;
  if (!range.empty()) {
    const std::vector<std::string> parts = absl::StrSplit(range, ':');
    const bool ok = parts.size() == 2 &&
                    (parts[0].empty() || absl::SimpleAtoi(parts[0], &begin)) &&
                    (parts[1].empty() || absl::SimpleAtoi(parts[1], &end));
    if (!ok || begin < 0 || end < begin || end > count) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "--scen_range takes A:B with 0 <= A <= B <= %d (this file's "
          "problems), got \"%s\"",
          count, range));
    }
  }
  return std::pair{begin, end};
}

// The map a scenario names: as given relative to the .scen file's folder,
// then by its base name there.
std::string MapPathFor(const std::string& scen_path,
                       const std::string& map_name) {
  const std::filesystem::path dir =
      std::filesystem::path(scen_path).parent_path();
  const std::filesystem::path as_given = dir / map_name;
  if (std::filesystem::exists(as_given)) return as_given.string();
  return (dir / std::filesystem::path(map_name).filename()).string();
}

std::vector<int> ActionsOf(const v1::Solution& s) {
  return std::vector<int>(s.actions().begin(), s.actions().end());
}

// One problem's search; fills what the stream says into `out`.
grpc::Status RunProblem(const CommonFlags& common, v1::Planner::Stub& stub,
                        const v1::CopsRequest& request,
                        v1::ScenarioResult* out) {
  grpc::ClientContext context;
  SetDeadline(common, context);
  auto reader = stub.Cops(&context, request);
  v1::CopsResponse event;
  bool has_simplest = false;
  while (reader->Read(&event)) {
    if (event.has_solution()) {
      const v1::Solution& s = event.solution();
      if (!has_simplest || s.complexity() < out->simplest().complexity()) {
        *out->mutable_simplest() = s;
        has_simplest = true;
      }
    } else if (event.has_summary()) {
      const v1::Summary& summary = event.summary();
      out->set_stop_reason(summary.stop_reason());
      out->set_solutions(summary.progress().solutions());
      out->set_nodes_expanded(summary.progress().nodes_expanded());
      out->set_elapsed_seconds(summary.progress().elapsed_seconds());
      if (summary.has_bfs_path()) {
        *out->mutable_bfs_path() = summary.bfs_path();
        out->set_bfs_turns(CountTurns(ActionsOf(summary.bfs_path())));
        out->set_shortest_moves(summary.bfs_path().actions_size());
      }
    }
  }
  if (has_simplest) {
    out->set_simplest_turns(CountTurns(ActionsOf(out->simplest())));
  }
  return reader->Finish();
}

void PrintText(const v1::ScenarioResult& r) {
  std::string head =
      absl::StrFormat("[%d] bucket %d (%d,%d)->(%d,%d)", r.index(), r.bucket(),
                      r.start().x(), r.start().y(), r.goal().x(), r.goal().y());
  if (r.has_error()) {
    std::printf("%s  error %s: %s\n", head.c_str(), r.error().code().c_str(),
                r.error().message().c_str());
  } else {
    const std::string simplest =
        r.has_simplest()
            ? absl::StrFormat("simplest %.2f bits, %d turns",
                              r.simplest().complexity(), r.simplest_turns())
            : std::string("no path found");
    std::printf(
        "%s  %d moves  %s  |  bfs %.2f bits, %d turns  |  %lld nodes  %.3f s  "
        "%s\n",
        head.c_str(), r.shortest_moves(), simplest.c_str(),
        r.bfs_path().complexity(), r.bfs_turns(),
        static_cast<long long>(r.nodes_expanded()), r.elapsed_seconds(),
        StopName(r.stop_reason()).c_str());
  }
  std::fflush(stdout);
}

}  // namespace

void AddScenarioFlags(Command& command, ScenarioFlags* flags) {
  command.Group("MovingAI scenarios");
  command.Text("scen", &flags->scen,
               "A MovingAI .scen file; plans --scen_index I, or every "
               "problem (--scen_range A:B) with one line per problem");
  // Any integer: the range this file allows is checked with the file read.
  command.Integer("scen_index", &flags->scen_index,
                  std::numeric_limits<int64_t>::min(),
                  "--scen: the problem to plan, 0-based in file order");
  command.Text("scen_range", &flags->scen_range,
               "--scen: problems A <= i < B to run (A:B, either may be "
               "empty)");
}

absl::StatusOr<std::vector<ScenarioProblem>> LoadScenarioProblems(
    const ScenarioFlags& flags, const AutomatonFlags& automaton) {
  const std::string& scen_path = flags.scen;
  if (!automaton.start.empty() || !automaton.goal.empty()) {
    return absl::InvalidArgumentError(
        "--scen gives the start and the goal: do not give --start or --goal "
        "too");
  }
  absl::StatusOr<std::string> text =
      ReadFileBounded(scen_path, kMaxInputFileBytes, "--scen");
  if (!text.ok()) return text.status();
  absl::StatusOr<std::vector<Scenario>> scenarios =
      ParseMovingAiScenarios(*text);
  if (!scenarios.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--scen ", scen_path, ": ", scenarios.status().message()));
  }
  absl::StatusOr<std::pair<int64_t, int64_t>> range =
      SelectedRange(flags, static_cast<int64_t>(scenarios->size()));
  if (!range.ok()) return range.status();
  const std::string& map_flag = automaton.map;
  // Maps by path, read and parsed once: a file usually names one map.
  std::map<std::string, std::pair<std::string, GridMap>> maps;
  std::vector<ScenarioProblem> out;
  for (int64_t i = range->first; i < range->second; ++i) {
    const Scenario& scenario = (*scenarios)[i];
    ScenarioProblem problem;
    problem.index = i;
    problem.scenario = scenario;
    problem.map_path =
        !map_flag.empty() ? map_flag : MapPathFor(scen_path, scenario.map_name);
    auto it = maps.find(problem.map_path);
    if (it == maps.end()) {
      absl::StatusOr<std::string> map_text = ReadMapFile(problem.map_path);
      if (!map_text.ok()) {
        return absl::InvalidArgumentError(absl::StrFormat(
            "--scen %s line %d names map %s: %s", scen_path, scenario.line,
            scenario.map_name, map_text.status().message()));
      }
      // Only the sizes are needed here: the server checks the rest.
      absl::StatusOr<GridMap> map =
          ParseMovingAiMap(*map_text, int64_t{1} << 40);
      if (!map.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(problem.map_path, ": ", map.status().message()));
      }
      it = maps.emplace(problem.map_path,
                        std::pair{*std::move(map_text), *std::move(map)})
               .first;
    }
    const GridMap& map = it->second.second;
    if (map.width != scenario.map_width || map.height != scenario.map_height) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "--scen %s line %d is for a %dx%d map, but %s is %dx%d", scen_path,
          scenario.line, scenario.map_width, scenario.map_height,
          problem.map_path, map.width, map.height));
    }
    problem.map_text = it->second.first;
    out.push_back(std::move(problem));
  }
  return out;
}

void ApplyScenario(const ScenarioProblem& problem, v1::CopsRequest* request) {
  v1::GridWorld* grid = request->mutable_automaton()->mutable_grid();
  grid->set_map(problem.map_text);
  *grid->mutable_start() = ToProto(problem.scenario.start);
  grid->clear_goals();
  grid->clear_goal_position();
  *grid->add_goals() = ToProto(problem.scenario.goal);
}

int RunScenarioBatch(const CommonFlags& common,
                     const std::vector<ScenarioProblem>& problems,
                     const v1::CopsRequest& base) {
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  int exit_status = kExitOk;
  for (const ScenarioProblem& problem : problems) {
    v1::CopsRequest request = base;
    ApplyScenario(problem, &request);
    request.set_include_bfs_path(true);
    v1::ScenarioResult result;
    result.set_index(problem.index);
    result.set_line(problem.scenario.line);
    result.set_bucket(problem.scenario.bucket);
    result.set_map(problem.map_path);
    *result.mutable_start() = ToProto(problem.scenario.start);
    *result.mutable_goal() = ToProto(problem.scenario.goal);
    result.set_scen_optimal_length(problem.scenario.optimal_length);
    const grpc::Status status = RunProblem(common, *stub, request, &result);
    if (!status.ok()) {
      v1::CliError* error = result.mutable_error();
      error->set_code(absl::StatusCodeToString(
          static_cast<absl::StatusCode>(status.error_code())));
      error->set_code_number(status.error_code());
      error->set_message(status.error_message());
      error->set_exit_status(kExitFailure);
      exit_status = kExitFailure;
    }
    if (Jsonl()) {
      if (!PrintJsonLine(result)) return kExitFailure;
    } else {
      PrintText(result);
    }
  }
  return exit_status;
}

}  // namespace kplan::client
