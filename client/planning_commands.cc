// kplan solve | cops | plan | scap: planning requests built from --spec
// and the flags, with results printed as text (ASCII rooms, a live progress
// line on stderr when it is a terminal) or as the response messages in JSON
// lines, and SVG figures.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>

#include "absl/status/statusor.h"
#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/output.h"
#include "client/render.h"
#include "client/request_flags.h"
#include "client/scenarios.h"
#include "core/maps/grid_paths.h"
#include "kplan/v1/planner.grpc.pb.h"

namespace kplan::client {
namespace {

// Rooms wider or taller than this are not printed as text.
constexpr int kMaxAsciiSide = 120;

// --start_state, --start_cell.
struct StartFlags {
  std::optional<int> start_state;
  std::string start_cell;
};

void AddStartFlags(Command& command, StartFlags* flags) {
  command.Group("Start");
  command.Integer("start_state", &flags->start_state, 0,
                  "Start state index (default: the automaton's)");
  command.Text("start_cell", &flags->start_cell,
               "Start cell X,Y of a grid world (instead of --start_state)");
}

struct SolveFlags {
  AutomatonFlags automaton;
  StartFlags start;
  bool values = false;
  std::string svg;
};

// What Cops and Plan share.
struct SearchFlags {
  AutomatonFlags automaton;
  EstimatorFlags estimator;
  BudgetFlags budget;
  StartFlags start;
  std::optional<int> progress_interval_ms;
  bool action_names = false;
  std::string svg;
};

struct CopsFlags : SearchFlags {
  std::string mode;
  bool bfs_path = false;
  ScenarioFlags scenarios;
};

struct PlanFlags : SearchFlags {
  std::optional<double> beta;
};

struct ScapFlags {
  AutomatonFlags automaton;
  EstimatorFlags estimator;
  BudgetFlags budget;
  std::optional<int> stage_length;
  std::string limits, betas, method, starts;
  std::optional<double> margin;
  bool values = false, action_names = false;
  std::string svg;
};

void AddSvgFlag(Command& command, std::string* svg) {
  command.Text("svg", svg, "Also write an SVG figure to this file");
}

void AddSearchFlags(Command& command, SearchFlags* flags) {
  AddAutomatonFlags(command, &flags->automaton);
  AddStartFlags(command, &flags->start);
  AddEstimatorFlags(command, &flags->estimator);
  AddBudgetFlags(command, &flags->budget, /*with_k=*/true);
  command.Group("Output");
  command.Integer("progress_interval_ms", &flags->progress_interval_ms, 1,
                  "Milliseconds between progress events (the server takes "
                  ">= 10; default 500)");
  command.Bool("action_names", &flags->action_names,
               "Repeat the action names in every solution "
               "(include_action_names; they are in the summary anyway)");
  AddSvgFlag(command, &flags->svg);
}

// Fills the automaton part every planning request shares.
template <typename Request>
absl::Status BuildCommon(const AutomatonFlags& flags, Request* request,
                         bool scenarios = false) {
  if (absl::Status s = LoadSpec(flags, request); !s.ok()) return s;
  if (absl::Status s = ApplyGridFlags(flags, request->mutable_automaton());
      !s.ok()) {
    return s;
  }
  if (!request->has_automaton() && !scenarios) {
    return absl::InvalidArgumentError(
        "no automaton: give --spec FILE.json, grid flags (--preset, --grid) "
        "or a map (--map, --scen)");
  }
  return absl::OkStatus();
}

// --start_state or --start_cell (one of them; either replaces the spec's).
template <typename Request>
absl::Status ApplyStartFlags(const StartFlags& flags, Request* request) {
  if (flags.start_state.has_value() && !flags.start_cell.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("give --start_state or --start_cell, not both (got ",
                     GivenText("start_state"), " and ", flags.start_cell, ")"));
  }
  if (flags.start_state.has_value()) {
    request->clear_start_cell();
    request->set_start_state(*flags.start_state);
  } else if (!flags.start_cell.empty()) {
    request->clear_start_state();
    if (absl::Status s = ParseCell("start_cell", flags.start_cell,
                                   request->mutable_start_cell());
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

// The flags of Cops and Plan requests besides their own.
template <typename Request>
absl::Status BuildSearch(const SearchFlags& flags, Request* request,
                         bool scenarios = false) {
  if (absl::Status s = BuildCommon(flags.automaton, request, scenarios);
      !s.ok()) {
    return s;
  }
  ApplyEstimatorFlags(flags.estimator, request->mutable_estimator());
  ApplyBudgetFlags(flags.budget, request->mutable_budget());
  if (absl::Status s = ApplyStartFlags(flags.start, request); !s.ok()) {
    return s;
  }
  if (flags.progress_interval_ms) {
    request->set_progress_interval_ms(*flags.progress_interval_ms);
  }
  if (flags.action_names) request->set_include_action_names(true);
  return absl::OkStatus();
}

bool WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  return static_cast<bool>(out);
}

Path PathOf(const google::protobuf::RepeatedPtrField<v1::Cell>& cells) {
  return Path(cells.begin(), cells.end());
}

// A live line on stderr for people watching (text output to a terminal).
bool ShowsProgress() { return !Jsonl() && isatty(STDERR_FILENO); }

void ProgressLine(const v1::Progress& p) {
  if (!ShowsProgress()) return;
  const double rate =
      p.elapsed_seconds() > 0 ? p.nodes_expanded() / p.elapsed_seconds() : 0;
  std::fprintf(stderr,
               "\r%lld solutions, %lld nodes, %.2f M nodes/s, frontier %lld, "
               "%.1f s   ",
               static_cast<long long>(p.solutions()),
               static_cast<long long>(p.nodes_expanded()), rate / 1e6,
               static_cast<long long>(p.frontier()), p.elapsed_seconds());
  std::fflush(stderr);
}

void ClearProgressLine() {
  if (ShowsProgress()) std::fprintf(stderr, "\r\033[K");
}

// " at (x,y)" for a cell the server sent, else "".
std::string AtCell(bool has_cell, const v1::Cell& cell) {
  return has_cell ? absl::StrFormat(" at (%d,%d)", cell.x(), cell.y()) : "";
}

// Streams Cops or Plan events. jsonl prints every event as received; text
// prints solutions as they arrive, then the summary and the room. A search
// that stopped on its node or memory budget has ended normally (status OK):
// its solutions are printed, then (text) a note on stderr says which budget
// stopped it, and the exit status is 0.
template <typename Response>
int ConsumeSearch(const std::string& svg, grpc::ClientContext& context,
                  grpc::ClientReader<Response>* reader) {
  Response event;
  std::vector<v1::Solution> found;
  v1::Summary summary;
  bool has_summary = false;
  while (reader->Read(&event)) {
    if (Jsonl() && !PrintJsonLine(event)) {
      context.TryCancel();
      reader->Finish();
      return kExitFailure;
    }
    if (event.has_solution()) {
      const v1::Solution& s = event.solution();
      if (!Jsonl()) {
        ClearProgressLine();
        std::printf(
            "#%-3lld complexity %.4f  reward %g  objective %.4f  "
            "nodes %lld  %.3f s  %s\n",
            static_cast<long long>(s.rank()), s.complexity(), s.reward(),
            s.objective(), static_cast<long long>(s.nodes_expanded()),
            s.elapsed_seconds(), s.digits().c_str());
        std::fflush(stdout);
      }
      found.push_back(s);
    } else if (event.has_progress()) {
      ProgressLine(event.progress());
    } else if (event.has_summary()) {
      summary = event.summary();
      has_summary = true;
    }
  }
  ClearProgressLine();
  const grpc::Status status = reader->Finish();
  if (has_summary && !Jsonl()) {
    const v1::Progress& p = summary.progress();
    std::printf(
        "stopped: %s after %lld solutions, %lld nodes, %.3f s "
        "(optimal reward %g from state %d%s)\n",
        StopName(summary.stop_reason()).c_str(),
        static_cast<long long>(p.solutions()),
        static_cast<long long>(p.nodes_expanded()), p.elapsed_seconds(),
        summary.optimal_reward(), summary.start_state(),
        AtCell(summary.has_start_cell(), summary.start_cell()).c_str());
    if (summary.has_bfs_path()) {
      const v1::Solution& bfs = summary.bfs_path();
      std::printf(
          "plain breadth-first search path: complexity %.4f, %d "
          "moves, %d turns  %s\n",
          bfs.complexity(), bfs.actions_size(),
          CountTurns(
              std::vector<int>(bfs.actions().begin(), bfs.actions().end())),
          bfs.digits().c_str());
    }
    if (summary.has_grid() && !found.empty()) {
      if (summary.grid().width() <= kMaxAsciiSide &&
          summary.grid().height() <= kMaxAsciiSide) {
        std::printf(
            "\nsequence #1:\n%s",
            AsciiRoom(summary.grid(), PathOf(found[0].cells())).c_str());
      } else {
        std::printf("(the %dx%d room is not drawn as text: use --svg FILE)\n",
                    summary.grid().width(), summary.grid().height());
      }
    }
    std::fflush(stdout);
  }
  if (has_summary && !svg.empty() && summary.has_grid()) {
    std::vector<Path> paths;
    std::vector<std::string> titles;
    for (const v1::Solution& s : found) {
      paths.push_back(PathOf(s.cells()));
      titles.push_back(absl::StrFormat("%d: %.2f", s.rank(), s.complexity()));
    }
    const std::string figure =
        summary.grid().map().empty()
            ? SvgTrajectories(summary.grid(), paths, titles)
            : SvgMap(summary.grid(), paths, titles,
                     PathOf(summary.bfs_path().cells()),
                     absl::StrFormat("BFS: %.2f",
                                     summary.bfs_path().complexity()));
    if (!WriteFile(svg, figure)) {
      return UsageError("cannot write --svg " + svg);
    }
  }
  if (!status.ok()) return ReportError(status);
  if (has_summary) {
    const std::string note = BudgetStopNote(summary);
    if (!note.empty()) Note(note);
  }
  return kExitOk;
}

absl::StatusOr<std::vector<double>> ParseList(const std::string& text,
                                              const char* flag) {
  std::vector<double> out;
  for (absl::string_view part : absl::StrSplit(text, ',', absl::SkipEmpty())) {
    double v;
    if (part == "inf" || part == "infinity") {
      v = std::numeric_limits<double>::infinity();
    } else if (!absl::SimpleAtod(part, &v)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--", flag, " must be numbers separated by commas, got \"",
          absl::CHexEscape(text), "\""));
    }
    out.push_back(v);
  }
  if (out.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, " must be numbers separated by commas, got \"",
                     absl::CHexEscape(text), "\""));
  }
  return out;
}

// One line per state: the state, V_0 and, in a grid world, its cell.
void PrintValues(const google::protobuf::RepeatedField<double>& values,
                 const google::protobuf::RepeatedPtrField<v1::Cell>& cells) {
  for (int s = 0; s < values.size(); ++s) {
    std::string cell;
    if (s < cells.size()) {
      cell = absl::StrFormat("\t%d,%d", cells[s].x(), cells[s].y());
    }
    std::printf("%d\t%.17g%s\n", s, values[s], cell.c_str());
  }
}

int RunSolve(const SolveFlags& flags, const CommonFlags& common,
             const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("solve takes no arguments");
  v1::SolveOptimalRequest request;
  if (absl::Status s = BuildCommon(flags.automaton, &request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyStartFlags(flags.start, &request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  const std::string& svg = flags.svg;
  request.set_include_values(flags.values || !svg.empty());
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  v1::SolveOptimalResponse response;
  grpc::Status status = stub->SolveOptimal(&context, request, &response);
  if (!status.ok()) return ReportError(status);
  if (Jsonl()) {
    if (!PrintJsonLine(response)) return kExitFailure;
  } else {
    const std::string from =
        absl::StrCat(response.start_state(),
                     AtCell(response.has_start_cell(), response.start_cell()));
    if (response.optimal_sequences() == UINT64_MAX) {
      // Past 2^64 the exact count is gone; the log still says how many.
      const double log10 = response.optimal_sequences_log2() * std::log10(2.0);
      const double exponent = std::floor(log10);
      std::printf("V_0(%s) = %g, about %.2fe%.0f optimal action sequences\n",
                  from.c_str(), response.value(),
                  std::pow(10.0, log10 - exponent), exponent);
    } else {
      std::printf(
          "V_0(%s) = %g, %llu optimal action sequences\n", from.c_str(),
          response.value(),
          static_cast<unsigned long long>(response.optimal_sequences()));
    }
    if (flags.values) {
      PrintValues(response.values(), response.state_cells());
    }
  }
  if (!svg.empty() && response.has_grid()) {
    std::vector<double> values(response.values().begin(),
                               response.values().end());
    if (!WriteFile(
            svg, SvgHeatMap(response.grid(), values, response.state_cells(), {},
                            {}, "V_0 (unconstrained)"))) {
      return UsageError("cannot write --svg " + svg);
    }
  }
  return kExitOk;
}

int RunCops(const CopsFlags& flags, const CommonFlags& common,
            const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("cops takes no arguments");
  v1::CopsRequest request;
  const ScenarioFlags& scenarios = flags.scenarios;
  if (absl::Status s = BuildSearch(flags, &request, scenarios.given());
      !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (flags.bfs_path) request.set_include_bfs_path(true);
  std::vector<ScenarioProblem> problems;
  if (scenarios.given()) {
    absl::StatusOr<std::vector<ScenarioProblem>> loaded =
        LoadScenarioProblems(scenarios, flags.automaton);
    if (!loaded.ok()) return UsageError(std::string(loaded.status().message()));
    problems = *std::move(loaded);
    if (scenarios.single()) {
      ApplyScenario(problems[0], &request);
      // The point of a scenario: the simplest paths next to a plain BFS's.
      if (!request.automaton().grid().has_horizon()) {
        request.set_include_bfs_path(true);
      }
    }
  }
  ApplyCopsModeFlag(flags.mode, &request);
  if (scenarios.given() && !scenarios.single()) {
    if (!flags.svg.empty()) {
      return UsageError(
          "--svg draws one search: give --scen_index with it, not a batch");
    }
    // A batch reports the simplest path of each problem: one by default.
    if (!request.budget().has_max_results()) {
      request.mutable_budget()->set_max_results(1);
    }
    return RunScenarioBatch(common, problems, request);
  }
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  auto reader = stub->Cops(&context, request);
  return ConsumeSearch(flags.svg, context, reader.get());
}

int RunPlan(const PlanFlags& flags, const CommonFlags& common,
            const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("plan takes no arguments");
  v1::PlanRequest request;
  if (absl::Status s = BuildSearch(flags, &request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (flags.beta) request.set_beta(*flags.beta);
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  auto reader = stub->Plan(&context, request);
  return ConsumeSearch(flags.svg, context, reader.get());
}

int RunScap(const ScapFlags& flags, const CommonFlags& common,
            const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("scap takes no arguments");
  v1::ScapRequest request;
  if (absl::Status s = BuildCommon(flags.automaton, &request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  ApplyEstimatorFlags(flags.estimator, request.mutable_estimator());
  ApplyBudgetFlags(flags.budget, request.mutable_budget());
  if (flags.stage_length) request.set_stage_length(*flags.stage_length);
  const std::string& limits = flags.limits;
  const std::string& betas = flags.betas;
  if (!limits.empty() && !betas.empty()) {
    return UsageError("give --limits (hard) or --betas (soft), not both");
  }
  if (!limits.empty()) {
    auto values = ParseList(limits, "limits");
    if (!values.ok()) return UsageError(std::string(values.status().message()));
    v1::ScapHard* hard = request.mutable_hard();
    hard->clear_limits();
    for (double v : *values) hard->add_limits(v);
  } else if (!betas.empty()) {
    auto values = ParseList(betas, "betas");
    if (!values.ok()) return UsageError(std::string(values.status().message()));
    v1::ScapSoft* soft = request.mutable_soft();
    soft->clear_betas();
    for (double v : *values) soft->add_betas(v);
  }
  const std::string& method = flags.method;
  const std::optional<double>& margin = flags.margin;
  if ((!method.empty() || margin.has_value()) && !request.has_hard()) {
    return UsageError(
        "--method and --margin set hard limits' options: give --limits (or a "
        "--spec with hard)");
  }
  if (method == "search") {
    request.mutable_hard()->set_method(v1::ADMISSIBLE_METHOD_SEARCH);
  } else if (method == "enumerate") {
    request.mutable_hard()->set_method(v1::ADMISSIBLE_METHOD_ENUMERATE);
  }
  if (margin.has_value()) request.mutable_hard()->set_margin(*margin);
  if (!flags.starts.empty()) {
    absl::StatusOr<std::vector<v1::Cell>> cells =
        ParseCells("starts", flags.starts);
    if (!cells.ok()) return UsageError(std::string(cells.status().message()));
    request.clear_start_states();
    request.clear_start_cells();
    for (const v1::Cell& c : *cells) *request.add_start_cells() = c;
  }
  if (flags.action_names) request.set_include_action_names(true);
  const bool svg = !flags.svg.empty();
  request.set_include_values(flags.values || svg);
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  auto reader = stub->Scap(&context, request);
  v1::ScapResponse event;
  v1::ScapResult result;
  while (reader->Read(&event)) {
    if (Jsonl() && !PrintJsonLine(event)) {
      context.TryCancel();
      reader->Finish();
      return kExitFailure;
    }
    if (event.has_progress() && ShowsProgress()) {
      const v1::ScapStageProgress& p = event.progress();
      std::fprintf(stderr, "\rstage %d of %d: |A_k| = %lld, %.1f s   ",
                   p.stage() + 1, p.stages(),
                   static_cast<long long>(p.admissible_sequences()),
                   p.elapsed_seconds());
    }
    if (event.has_result()) result = event.result();
  }
  ClearProgressLine();
  grpc::Status status = reader->Finish();
  if (!status.ok()) return ReportError(status);
  std::vector<Path> paths;
  std::vector<std::string> labels;
  for (const v1::ScapPlan& plan : result.plans()) {
    paths.push_back(PathOf(plan.cells()));
    labels.push_back(
        std::string(1, static_cast<char>('A' + labels.size() % 26)));
    if (Jsonl()) continue;
    const std::string from =
        absl::StrCat("from state ", plan.start_state(),
                     AtCell(plan.has_start_cell(), plan.start_cell()));
    if (!plan.feasible()) {
      std::printf("%s: no plan satisfies the limits\n", from.c_str());
      continue;
    }
    std::string stages;
    for (double c : plan.stage_complexity()) {
      absl::StrAppendFormat(&stages, " %.2f", c);
    }
    std::printf("%s: reward %g, objective %.4f, stage K:%s\n  %s\n",
                from.c_str(), plan.reward(), plan.objective(), stages.c_str(),
                plan.digits().c_str());
    if (result.has_grid()) {
      std::printf("%s", AsciiRoom(result.grid(), PathOf(plan.cells())).c_str());
    }
  }
  if (!Jsonl()) {
    std::string sizes;
    for (int64_t n : result.admissible_sequences()) {
      absl::StrAppend(&sizes, " ", n);
    }
    if (!sizes.empty()) std::printf("|A_k| per stage:%s\n", sizes.c_str());
    std::printf("solved in %.3f s\n", result.elapsed_seconds());
    if (flags.values) {
      PrintValues(result.values(), result.state_cells());
    }
  }
  if (svg && result.has_grid()) {
    std::vector<double> values(result.values().begin(), result.values().end());
    const std::string title = limits.empty()
                                  ? absl::StrCat("SCAP soft, beta ", betas)
                                  : absl::StrCat("SCAP hard, L = ", limits);
    if (!WriteFile(flags.svg,
                   SvgHeatMap(result.grid(), values, result.state_cells(),
                              paths, labels, title))) {
      return UsageError("cannot write --svg " + flags.svg);
    }
  }
  return kExitOk;
}

}  // namespace

void AddSolveCommand(CommandLine& line) {
  Command& command =
      line.Add("solve", "Optimal value and number of optimal sequences (DP)");
  SolveFlags* flags = command.Runs(RunSolve);
  AddAutomatonFlags(command, &flags->automaton);
  AddStartFlags(command, &flags->start);
  command.Group("Output");
  command.Bool("values", &flags->values,
               "V_0 of every state (with its cell in a grid world)");
  AddSvgFlag(command, &flags->svg);
}

void AddCopsCommand(CommandLine& line) {
  Command& command =
      line.Add("cops", "Stream low-complexity optimal sequences (COPS)");
  CopsFlags* flags = command.Runs(RunCops);
  AddSearchFlags(command, flags);
  command.Group("COPS");
  AddCopsModeFlag(command, &flags->mode);
  command.Bool("bfs_path", &flags->bfs_path,
               "Also return the path a plain breadth-first search finds "
               "(include_bfs_path; grid worlds with the default horizon)");
  AddScenarioFlags(command, &flags->scenarios);
}

void AddPlanCommand(CommandLine& line) {
  Command& command =
      line.Add("plan", "Stream sequences by reward - beta * complexity");
  PlanFlags* flags = command.Runs(RunPlan);
  AddSearchFlags(command, flags);
  command.Group("Objective");
  command.Number("beta", &flags->beta, 0.0,
                 "Bits of complexity worth one unit of reward (default 0)");
}

void AddScapCommand(CommandLine& line) {
  Command& command =
      line.Add("scap", "Stage-wise complexity-limited plans and values (SCAP)");
  ScapFlags* flags = command.Runs(RunScap);
  AddAutomatonFlags(command, &flags->automaton);
  AddEstimatorFlags(command, &flags->estimator);
  AddBudgetFlags(command, &flags->budget, /*with_k=*/false);
  command.Group("SCAP");
  command.Integer("stage_length", &flags->stage_length, 1,
                  "Actions per stage (default 12)");
  command.Text("limits", &flags->limits,
               "Hard: complexity limit per stage, one or one per stage "
               "(comma-separated; inf for none)");
  command.Text("betas", &flags->betas,
               "Soft: penalty per stage, one or one per stage");
  command.Choice("method", &flags->method, {"enumerate", "search"},
                 "enumerate or search",
                 "Hard: enumerate or search (default enumerate)");
  command.Number("margin", &flags->margin, 0.0,
                 "Hard, search: margin delta (default 2)");
  command.Text("starts", &flags->starts,
               "Start cells X,Y;X,Y;... of a grid world to extract plans "
               "from");
  command.Group("Output");
  command.Bool("values", &flags->values,
               "V_0 of every state (with its cell in a grid world)");
  command.Bool("action_names", &flags->action_names,
               "Repeat the action names in every plan (include_action_names)");
  AddSvgFlag(command, &flags->svg);
}

}  // namespace kplan::client
