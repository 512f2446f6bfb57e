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

#include "absl/flags/flag.h"
#include "absl/status/statusor.h"
#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/channel.h"
#include "client/command_line.h"
#include "client/commands.h"
#include "client/output.h"
#include "client/render.h"
#include "client/request_flags.h"
#include "client/scenarios.h"
#include "core/maps/grid_paths.h"
#include "kplan/v1/planner.grpc.pb.h"

ABSL_FLAG(std::string, svg, "",
          "solve, cops, plan, scap: also write an SVG figure to this file");
ABSL_FLAG(std::string, mode, "",
          "cops, loadtest: paper or exact (default: the spec's mode, else "
          "paper)");
ABSL_FLAG(std::optional<double>, beta, std::nullopt,
          "plan: bits of complexity worth one unit of reward, finite and >= 0 "
          "(default 0)");
ABSL_FLAG(std::optional<int>, start_state, std::nullopt,
          "solve, cops, plan: start state index >= 0 (default: the "
          "automaton's)");
ABSL_FLAG(std::string, start_cell, "",
          "solve, cops, plan: start cell X,Y of a grid world (instead of "
          "--start_state)");
ABSL_FLAG(std::optional<int>, progress_interval_ms, std::nullopt,
          "cops, plan: milliseconds between progress events (the server "
          "takes >= 10; default 500)");
ABSL_FLAG(std::optional<int>, stage_length, std::nullopt,
          "scap: actions per stage, >= 1 (default 12)");
ABSL_FLAG(std::string, limits, "",
          "scap hard: complexity limit per stage, one or one per stage "
          "(comma-separated; inf for none)");
ABSL_FLAG(std::string, betas, "",
          "scap soft: penalty per stage, one or one per stage");
ABSL_FLAG(std::string, method, "",
          "scap hard: enumerate or search (default enumerate)");
ABSL_FLAG(std::optional<double>, margin, std::nullopt,
          "scap hard, search: margin delta, finite and >= 0 (default 2)");
ABSL_FLAG(std::string, starts, "",
          "scap: start cells X,Y;X,Y;... of a grid world to extract plans "
          "from");
ABSL_FLAG(bool, values, false,
          "solve, scap: V_0 of every state (with its cell in a grid world)");
ABSL_FLAG(bool, bfs_path, false,
          "cops: also return the path a plain breadth-first search finds "
          "(include_bfs_path; grid worlds with the default horizon)");
ABSL_FLAG(bool, action_names, false,
          "cops, plan, scap: repeat the action names in every solution or "
          "plan (include_action_names; they are in the summary anyway)");

namespace kplan::client {
namespace {

// Rooms wider or taller than this are not printed as text.
constexpr int kMaxAsciiSide = 120;

// Fills the automaton part every planning request shares.
template <typename Request>
absl::Status BuildCommon(Request* request) {
  if (absl::Status s = LoadSpec(request); !s.ok()) return s;
  if (absl::Status s = ApplyGridFlags(request->mutable_automaton()); !s.ok()) {
    return s;
  }
  if (!request->has_automaton() && !HasScenarioFlags()) {
    return absl::InvalidArgumentError(
        "no automaton: give --spec FILE.json, grid flags (--preset, --grid) "
        "or a map (--map, --scen)");
  }
  return absl::OkStatus();
}

// --start_state or --start_cell (one of them; either replaces the spec's).
template <typename Request>
absl::Status ApplyStartFlags(Request* request) {
  absl::StatusOr<std::optional<int>> state = FlagAtLeast(FLAGS_start_state, 0);
  if (!state.ok()) return state.status();
  const std::string cell = absl::GetFlag(FLAGS_start_cell);
  if (state->has_value() && !cell.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("give --start_state or --start_cell, not both (got ",
                     GivenText("start_state"), " and ", cell, ")"));
  }
  if (state->has_value()) {
    request->clear_start_cell();
    request->set_start_state(**state);
  } else if (!cell.empty()) {
    request->clear_start_state();
    if (absl::Status s =
            ParseCell("start_cell", cell, request->mutable_start_cell());
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

// The flags of Cops and Plan requests besides their own.
template <typename Request>
absl::Status BuildSearch(Request* request) {
  if (absl::Status s = BuildCommon(request); !s.ok()) return s;
  if (absl::Status s = ApplyEstimatorFlags(request->mutable_estimator());
      !s.ok()) {
    return s;
  }
  if (absl::Status s = ApplyBudgetFlags(request->mutable_budget()); !s.ok()) {
    return s;
  }
  if (absl::Status s = ApplyStartFlags(request); !s.ok()) return s;
  absl::StatusOr<std::optional<int>> interval =
      FlagAtLeast(FLAGS_progress_interval_ms, 1);
  if (!interval.ok()) return interval.status();
  if (interval->has_value()) request->set_progress_interval_ms(**interval);
  if (absl::GetFlag(FLAGS_action_names))
    request->set_include_action_names(true);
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
int ConsumeSearch(grpc::ClientContext& context,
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
  const std::string svg = absl::GetFlag(FLAGS_svg);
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

}  // namespace

int RunSolve(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("solve takes no arguments");
  v1::SolveOptimalRequest request;
  if (absl::Status s = BuildCommon(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyStartFlags(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  const std::string svg = absl::GetFlag(FLAGS_svg);
  request.set_include_values(absl::GetFlag(FLAGS_values) || !svg.empty());
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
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
    if (absl::GetFlag(FLAGS_values)) {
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

int RunCops(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("cops takes no arguments");
  v1::CopsRequest request;
  if (absl::Status s = BuildSearch(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::GetFlag(FLAGS_bfs_path)) request.set_include_bfs_path(true);
  std::vector<ScenarioProblem> problems;
  if (HasScenarioFlags()) {
    absl::StatusOr<std::vector<ScenarioProblem>> loaded =
        LoadScenarioProblems();
    if (!loaded.ok()) return UsageError(std::string(loaded.status().message()));
    problems = *std::move(loaded);
    if (SingleScenario()) {
      ApplyScenario(problems[0], &request);
      // The point of a scenario: the simplest paths next to a plain BFS's.
      if (!request.automaton().grid().has_horizon()) {
        request.set_include_bfs_path(true);
      }
    }
  }
  const std::string mode = absl::GetFlag(FLAGS_mode);
  if (mode == "paper" ||
      (mode.empty() && request.mode() == v1::COPS_MODE_UNSPECIFIED)) {
    request.set_mode(v1::COPS_MODE_PAPER);
  } else if (mode == "exact") {
    request.set_mode(v1::COPS_MODE_EXACT);
  } else if (!mode.empty()) {
    return UsageError(
        std::string(FlagError("mode", "paper or exact").message()));
  }
  if (HasScenarioFlags() && !SingleScenario()) {
    if (!absl::GetFlag(FLAGS_svg).empty()) {
      return UsageError(
          "--svg draws one search: give --scen_index with it, not a batch");
    }
    // A batch reports the simplest path of each problem: one by default.
    if (!request.budget().has_max_results()) {
      request.mutable_budget()->set_max_results(1);
    }
    return RunScenarioBatch(problems, request);
  }
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  auto reader = stub->Cops(&context, request);
  return ConsumeSearch(context, reader.get());
}

int RunPlan(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("plan takes no arguments");
  v1::PlanRequest request;
  if (absl::Status s = BuildSearch(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  absl::StatusOr<std::optional<double>> beta = FlagAtLeast(FLAGS_beta, 0.0);
  if (!beta.ok()) return UsageError(std::string(beta.status().message()));
  if (beta->has_value()) request.set_beta(**beta);
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  auto reader = stub->Plan(&context, request);
  return ConsumeSearch(context, reader.get());
}

int RunScap(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("scap takes no arguments");
  v1::ScapRequest request;
  if (absl::Status s = BuildCommon(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyEstimatorFlags(request.mutable_estimator());
      !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyBudgetFlags(request.mutable_budget()); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  absl::StatusOr<std::optional<int>> stage_length =
      FlagAtLeast(FLAGS_stage_length, 1);
  if (!stage_length.ok()) {
    return UsageError(std::string(stage_length.status().message()));
  }
  if (stage_length->has_value()) request.set_stage_length(**stage_length);
  const std::string limits = absl::GetFlag(FLAGS_limits);
  const std::string betas = absl::GetFlag(FLAGS_betas);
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
  const std::string method = absl::GetFlag(FLAGS_method);
  absl::StatusOr<std::optional<double>> margin = FlagAtLeast(FLAGS_margin, 0.0);
  if (!margin.ok()) return UsageError(std::string(margin.status().message()));
  if ((!method.empty() || margin->has_value()) && !request.has_hard()) {
    return UsageError(
        "--method and --margin set hard limits' options: give --limits (or a "
        "--spec with hard)");
  }
  if (method == "search") {
    request.mutable_hard()->set_method(v1::ADMISSIBLE_METHOD_SEARCH);
  } else if (method == "enumerate") {
    request.mutable_hard()->set_method(v1::ADMISSIBLE_METHOD_ENUMERATE);
  } else if (!method.empty()) {
    return UsageError(
        std::string(FlagError("method", "enumerate or search").message()));
  }
  if (margin->has_value()) request.mutable_hard()->set_margin(**margin);
  if (!absl::GetFlag(FLAGS_starts).empty()) {
    absl::StatusOr<std::vector<v1::Cell>> cells =
        ParseCells("starts", absl::GetFlag(FLAGS_starts));
    if (!cells.ok()) return UsageError(std::string(cells.status().message()));
    request.clear_start_states();
    request.clear_start_cells();
    for (const v1::Cell& c : *cells) *request.add_start_cells() = c;
  }
  if (absl::GetFlag(FLAGS_action_names)) request.set_include_action_names(true);
  const bool svg = !absl::GetFlag(FLAGS_svg).empty();
  request.set_include_values(absl::GetFlag(FLAGS_values) || svg);
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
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
    if (absl::GetFlag(FLAGS_values)) {
      PrintValues(result.values(), result.state_cells());
    }
  }
  if (svg && result.has_grid()) {
    std::vector<double> values(result.values().begin(), result.values().end());
    const std::string title = limits.empty()
                                  ? absl::StrCat("SCAP soft, beta ", betas)
                                  : absl::StrCat("SCAP hard, L = ", limits);
    if (!WriteFile(absl::GetFlag(FLAGS_svg),
                   SvgHeatMap(result.grid(), values, result.state_cells(),
                              paths, labels, title))) {
      return UsageError("cannot write --svg " + absl::GetFlag(FLAGS_svg));
    }
  }
  return kExitOk;
}

}  // namespace kplan::client
