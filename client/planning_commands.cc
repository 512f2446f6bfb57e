// kplan solve | cops | plan | scap: planning requests built from --spec
// and the flags, with results printed as text (ASCII rooms) or JSON lines,
// a live progress line on stderr when it is a terminal, and SVG figures.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "absl/flags/flag.h"
#include "absl/status/statusor.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/render.h"
#include "client/request_flags.h"
#include "kplan/v1/planner.grpc.pb.h"

ABSL_FLAG(std::string, format, "text", "Output: text or jsonl");
ABSL_FLAG(std::string, svg, "", "Also write an SVG figure to this file");
ABSL_FLAG(std::string, mode, "paper", "cops: paper or exact");
ABSL_FLAG(double, beta, 0, "plan: bits of complexity worth one unit of reward");
ABSL_FLAG(int, start_state, -1, "Start state index (default: the automaton's)");
ABSL_FLAG(int, progress_interval_ms, 0, "Milliseconds between progress events");
ABSL_FLAG(int, stage_length, 0, "scap: actions per stage (default 12)");
ABSL_FLAG(std::string, limits, "",
          "scap hard: complexity limit per stage, one or one per stage "
          "(comma-separated; inf for none)");
ABSL_FLAG(std::string, betas, "",
          "scap soft: penalty per stage, one or one per stage");
ABSL_FLAG(std::string, method, "enumerate", "scap hard: enumerate or search");
ABSL_FLAG(double, margin, -1, "scap hard, search: margin delta (default 2)");
ABSL_FLAG(std::string, starts, "",
          "scap: start cells X,Y;X,Y;... (grids) to extract plans from");
ABSL_FLAG(bool, values, false, "solve/scap: print V_0 of every state");

namespace kplan::client {
namespace {

bool Jsonl() { return absl::GetFlag(FLAGS_format) == "jsonl"; }

absl::Status CheckFormat() {
  const std::string f = absl::GetFlag(FLAGS_format);
  if (f != "text" && f != "jsonl") {
    return absl::InvalidArgumentError("--format must be text or jsonl, got " +
                                      f);
  }
  return absl::OkStatus();
}

// Fills the automaton and estimator parts every planning request shares.
template <typename Request>
absl::Status BuildCommon(Request* request) {
  if (absl::Status s = CheckFormat(); !s.ok()) return s;
  if (absl::Status s = LoadSpec(request); !s.ok()) return s;
  if (absl::Status s = ApplyGridFlags(request->mutable_automaton()); !s.ok()) {
    return s;
  }
  if (!request->has_automaton()) {
    return absl::InvalidArgumentError(
        "no automaton: give --spec FILE.json or grid flags (--preset, --grid)");
  }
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

void ProgressLine(const v1::Progress& p) {
  if (!isatty(STDERR_FILENO)) return;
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

// Streams Cops or Plan events; prints solutions as they arrive. A search that
// stopped on its node or memory budget has ended normally (status OK): its
// solutions are printed, then a note on stderr says which budget stopped it,
// and the exit status is 0.
template <typename Response>
int ConsumeSearch(grpc::ClientReader<Response>* reader) {
  Response event;
  std::vector<v1::Solution> found;
  v1::Summary summary;
  bool has_summary = false;
  while (reader->Read(&event)) {
    if (event.has_solution()) {
      const v1::Solution& s = event.solution();
      if (Jsonl()) {
        std::printf("%s\n", JsonSolution(s).c_str());
      } else {
        if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\r\033[K");
        std::printf(
            "#%-3lld complexity %.4f  reward %g  objective %.4f  "
            "nodes %lld  %.3f s  %s\n",
            static_cast<long long>(s.rank()), s.complexity(), s.reward(),
            s.objective(), static_cast<long long>(s.nodes_expanded()),
            s.elapsed_seconds(), s.digits().c_str());
      }
      std::fflush(stdout);
      found.push_back(s);
    } else if (event.has_progress()) {
      ProgressLine(event.progress());
    } else if (event.has_summary()) {
      summary = event.summary();
      has_summary = true;
    }
  }
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\r\033[K");
  const grpc::Status status = reader->Finish();
  if (has_summary) {
    const v1::Progress& p = summary.progress();
    if (Jsonl()) {
      std::printf("%s\n", JsonSearchSummary(summary).c_str());
    } else {
      std::printf(
          "stopped: %s after %lld solutions, %lld nodes, %.3f s "
          "(optimal reward %g)\n",
          StopName(summary.stop_reason()).c_str(),
          static_cast<long long>(p.solutions()),
          static_cast<long long>(p.nodes_expanded()), p.elapsed_seconds(),
          summary.optimal_reward());
      if (summary.has_grid() && !found.empty()) {
        std::printf(
            "\nsequence #1:\n%s",
            AsciiRoom(summary.grid(), PathOf(found[0].cells())).c_str());
      }
    }
    const std::string svg = absl::GetFlag(FLAGS_svg);
    if (!svg.empty() && summary.has_grid()) {
      std::vector<Path> paths;
      std::vector<std::string> titles;
      for (const v1::Solution& s : found) {
        paths.push_back(PathOf(s.cells()));
        titles.push_back(absl::StrFormat("%d: %.2f", s.rank(), s.complexity()));
      }
      if (!WriteFile(svg, SvgTrajectories(summary.grid(), paths, titles))) {
        return UsageError("cannot write --svg " + svg);
      }
    }
  }
  if (!status.ok()) return ReportError(status);
  if (has_summary) {
    std::fflush(stdout);
    const std::string note = BudgetStopNote(summary);
    if (!note.empty()) std::fprintf(stderr, "kplan: %s\n", note.c_str());
  }
  return kExitOk;
}

// Jsonl prints each solution's action names as it arrives, before the
// Summary (which has them once): ask for them in every solution.
template <typename Request>
void AskActionNamesIfPrinted(Request* request) {
  if (Jsonl()) request->set_include_action_names(true);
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
          flag, " must be numbers separated by commas, got \"", text, "\""));
    }
    out.push_back(v);
  }
  return out;
}

// Width of the grid the server will build, for turning cells into states.
int GridWidth(const v1::GridWorld& g) {
  if (g.has_width()) return g.width();
  if (g.has_size()) return g.size();
  if (g.preset() == v1::GRID_PRESET_EVAL2_CORNER ||
      g.preset() == v1::GRID_PRESET_EVAL2_CENTER) {
    return 60;
  }
  return 0;
}

}  // namespace

int RunSolve(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("solve takes no arguments");
  v1::SolveOptimalRequest request;
  if (absl::Status s = BuildCommon(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::GetFlag(FLAGS_start_state) >= 0) {
    request.set_start_state(absl::GetFlag(FLAGS_start_state));
  }
  request.set_include_values(absl::GetFlag(FLAGS_values));
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  v1::SolveOptimalResponse response;
  grpc::Status status = stub->SolveOptimal(&context, request, &response);
  if (!status.ok()) return ReportError(status);
  const bool saturated = response.optimal_sequences() == UINT64_MAX;
  if (Jsonl()) {
    std::printf(
        "{\"value\":%.17g,\"start_state\":%d,\"optimal_sequences\":%llu,"
        "\"optimal_sequences_log2\":%.17g}\n",
        response.value(), response.start_state(),
        static_cast<unsigned long long>(response.optimal_sequences()),
        response.optimal_sequences_log2());
  } else if (saturated) {
    // Past 2^64 the exact count is gone; the log still says how many.
    const double log10 = response.optimal_sequences_log2() * std::log10(2.0);
    const double exponent = std::floor(log10);
    std::printf("V_0(%d) = %g, about %.2fe%.0f optimal action sequences\n",
                response.start_state(), response.value(),
                std::pow(10.0, log10 - exponent), exponent);
  } else {
    std::printf("V_0(%d) = %g, %llu optimal action sequences\n",
                response.start_state(), response.value(),
                static_cast<unsigned long long>(response.optimal_sequences()));
  }
  for (int s = 0; s < response.values_size(); ++s) {
    std::printf("%d\t%.17g\n", s, response.values(s));
  }
  const std::string svg = absl::GetFlag(FLAGS_svg);
  if (!svg.empty() && response.has_grid()) {
    std::vector<double> values(response.values().begin(),
                               response.values().end());
    if (!WriteFile(svg, SvgHeatMap(response.grid(), values, {}, {},
                                   "V_0 (unconstrained)"))) {
      return UsageError("cannot write --svg " + svg);
    }
  }
  return kExitOk;
}

int RunCops(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("cops takes no arguments");
  v1::CopsRequest request;
  if (absl::Status s = BuildCommon(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyEstimatorFlags(request.mutable_estimator());
      !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  ApplyBudgetFlags(request.mutable_budget());
  const std::string mode = absl::GetFlag(FLAGS_mode);
  if (mode == "paper") {
    request.set_mode(v1::COPS_MODE_PAPER);
  } else if (mode == "exact") {
    request.set_mode(v1::COPS_MODE_EXACT);
  } else {
    return UsageError("--mode must be paper or exact, got " + mode);
  }
  if (absl::GetFlag(FLAGS_start_state) >= 0) {
    request.set_start_state(absl::GetFlag(FLAGS_start_state));
  }
  if (absl::GetFlag(FLAGS_progress_interval_ms) > 0) {
    request.set_progress_interval_ms(absl::GetFlag(FLAGS_progress_interval_ms));
  }
  AskActionNamesIfPrinted(&request);
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  auto reader = stub->Cops(&context, request);
  return ConsumeSearch(reader.get());
}

int RunPlan(const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("plan takes no arguments");
  v1::PlanRequest request;
  if (absl::Status s = BuildCommon(&request); !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  if (absl::Status s = ApplyEstimatorFlags(request.mutable_estimator());
      !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  ApplyBudgetFlags(request.mutable_budget());
  request.set_beta(absl::GetFlag(FLAGS_beta));
  if (absl::GetFlag(FLAGS_start_state) >= 0) {
    request.set_start_state(absl::GetFlag(FLAGS_start_state));
  }
  if (absl::GetFlag(FLAGS_progress_interval_ms) > 0) {
    request.set_progress_interval_ms(absl::GetFlag(FLAGS_progress_interval_ms));
  }
  AskActionNamesIfPrinted(&request);
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  auto reader = stub->Plan(&context, request);
  return ConsumeSearch(reader.get());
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
  if (absl::GetFlag(FLAGS_stage_length) > 0) {
    request.set_stage_length(absl::GetFlag(FLAGS_stage_length));
  }
  const std::string limits = absl::GetFlag(FLAGS_limits);
  const std::string betas = absl::GetFlag(FLAGS_betas);
  if (!limits.empty() && !betas.empty()) {
    return UsageError("give --limits (hard) or --betas (soft), not both");
  }
  if (!limits.empty()) {
    auto values = ParseList(limits, "--limits");
    if (!values.ok()) return UsageError(std::string(values.status().message()));
    v1::ScapHard* hard = request.mutable_hard();
    hard->clear_limits();
    for (double v : *values) hard->add_limits(v);
    const std::string method = absl::GetFlag(FLAGS_method);
    if (method == "search") {
      hard->set_method(v1::ADMISSIBLE_METHOD_SEARCH);
    } else if (method != "enumerate") {
      return UsageError("--method must be enumerate or search, got " + method);
    }
    if (absl::GetFlag(FLAGS_margin) >= 0) {
      hard->set_margin(absl::GetFlag(FLAGS_margin));
    }
  } else if (!betas.empty()) {
    auto values = ParseList(betas, "--betas");
    if (!values.ok()) return UsageError(std::string(values.status().message()));
    v1::ScapSoft* soft = request.mutable_soft();
    soft->clear_betas();
    for (double v : *values) soft->add_betas(v);
  }
  if (!absl::GetFlag(FLAGS_starts).empty()) {
    const int width = request.automaton().has_grid()
                          ? GridWidth(request.automaton().grid())
                          : 0;
    if (width == 0)
      return UsageError("--starts needs a grid with a known width");
    request.clear_start_states();
    for (absl::string_view part :
         absl::StrSplit(absl::GetFlag(FLAGS_starts), ';', absl::SkipEmpty())) {
      v1::Cell cell;
      if (absl::Status s = ParseCell(std::string(part), &cell); !s.ok()) {
        return UsageError(std::string(s.message()));
      }
      request.add_start_states((cell.y() - 1) * width + (cell.x() - 1));
    }
  }
  const bool svg = !absl::GetFlag(FLAGS_svg).empty();
  request.set_include_values(absl::GetFlag(FLAGS_values) || svg);
  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  auto reader = stub->Scap(&context, request);
  v1::ScapResponse event;
  v1::ScapResult result;
  while (reader->Read(&event)) {
    if (event.has_progress() && isatty(STDERR_FILENO)) {
      const v1::ScapStageProgress& p = event.progress();
      std::fprintf(stderr, "\rstage %d of %d: |A_k| = %lld, %.1f s   ",
                   p.stage() + 1, p.stages(),
                   static_cast<long long>(p.admissible_sequences()),
                   p.elapsed_seconds());
    }
    if (event.has_result()) result = event.result();
  }
  if (isatty(STDERR_FILENO)) std::fprintf(stderr, "\r\033[K");
  grpc::Status status = reader->Finish();
  if (!status.ok()) return ReportError(status);
  std::vector<Path> paths;
  std::vector<std::string> labels;
  for (const v1::ScapPlan& plan : result.plans()) {
    if (Jsonl()) {
      std::printf("%s\n", JsonScapPlan(plan, result.action_names()).c_str());
    } else if (!plan.feasible()) {
      std::printf("from state %d: no plan satisfies the limits\n",
                  plan.start_state());
    } else {
      std::string stages;
      for (double c : plan.stage_complexity()) {
        absl::StrAppendFormat(&stages, " %.2f", c);
      }
      std::printf(
          "from state %d: reward %g, objective %.4f, stage K:%s\n  %s\n",
          plan.start_state(), plan.reward(), plan.objective(), stages.c_str(),
          plan.digits().c_str());
      if (result.has_grid()) {
        std::printf("%s",
                    AsciiRoom(result.grid(), PathOf(plan.cells())).c_str());
      }
    }
    paths.push_back(PathOf(plan.cells()));
    labels.push_back(
        std::string(1, static_cast<char>('A' + labels.size() % 26)));
  }
  if (Jsonl()) {
    std::printf("%s\n",
                JsonScapSummary(result, absl::GetFlag(FLAGS_values)).c_str());
  } else {
    std::string sizes;
    for (int64_t n : result.admissible_sequences()) {
      absl::StrAppend(&sizes, " ", n);
    }
    if (!sizes.empty()) std::printf("|A_k| per stage:%s\n", sizes.c_str());
    std::printf("solved in %.3f s\n", result.elapsed_seconds());
    if (absl::GetFlag(FLAGS_values)) {
      for (int s = 0; s < result.values_size(); ++s) {
        std::printf("%d\t%.17g\n", s, result.values(s));
      }
    }
  }
  if (svg && result.has_grid()) {
    std::vector<double> values(result.values().begin(), result.values().end());
    const std::string title = limits.empty()
                                  ? absl::StrCat("SCAP soft, beta ", betas)
                                  : absl::StrCat("SCAP hard, L = ", limits);
    if (!WriteFile(absl::GetFlag(FLAGS_svg),
                   SvgHeatMap(result.grid(), values, paths, labels, title))) {
      return UsageError("cannot write --svg " + absl::GetFlag(FLAGS_svg));
    }
  }
  return kExitOk;
}

}  // namespace kplan::client
