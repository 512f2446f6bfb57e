// Planning on generated grid maps (tools/maps/map_generators.h): the DP and
// COPS (paper and exact modes) on maze, rooms, random (20% blocked) and open
// maps of 64x64 .. 512x512 cells with 4-connected moves, for a start/goal
// pair whose shortest path has about 100, 200, 400 or 1000 moves.
//
// Instance: map seed 1 (kinds: see kKinds); the start is the free cell nearest
// (1,1), the goal a seeded (seed 1) choice among the cells exactly d BFS moves
// away (ProblemAtDistance); horizon T = d - 1 (ShortestPathMoves), so the
// optimal runs are exactly the shortest paths and COPS orders shortest paths by
// BDM. Table: the published 4-symbol ctm-b4-d12 from KPLAN_SHARED_DIR (skipped
// with a message if absent); BDM recursive, block 12, min length 2.
// 8-connected maps are not measured here (no published 8-symbol table).
//
// Budgets, so that every run ends: the DP and the search together stay
// within kMemoryBudget (2 GiB; the search gets what the DP and the bound
// leave), at most kMaxNodes (20 M) expansions and kDeadline (30 s) per
// search; both budgets can be raised from the environment; a search
// that hits one stops cleanly and the label says which (stop=...).
//
// Counters (times in seconds, memory in MB = 1e6 bytes):
//   d, T, states, dp_s, dp_MB    the instance and the DP
//   first_s, first_nodes         search time and expansions to path 1
//   tenth_s, tenth_nodes         the same to path 10 (0 if not reached)
//   results, nodes, nodes/s      paths found, expansions in all, rate
//   B/node                       arena bytes per node + open-list entry
//   peak_MB                      search memory at the end (its peak)
//   total_MB                     dp_MB + peak_MB (+ the bound, exact mode)
//   rss_MB                       the process's peak RSS during the run
//   K_first                      BDM of the first path (bits)
//   goal                         1 if path 1 came within 10 s (DP included)
//                                and 2 GB in all, else 0
// Rerun one row: build/bench/map_bench
// --benchmark_filter='Paper/rooms/256/d400'
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/automaton/grid_world.h"
#include "core/budget/work_budget.h"
#include "core/complexity/ctm_table_io.h"
#include "core/maps/grid_paths.h"
#include "core/planning/completion_bound.h"
#include "core/planning/dynamic_programming.h"
#include "core/planning/plan_search.h"
#include "tools/maps/map_generators.h"

namespace kplan {
namespace {

// Defaults; KPLAN_MAP_BENCH_MAX_MB and KPLAN_MAP_BENCH_MAX_NODES override
// them (e.g. to see how far past the budget a first path lies).
int64_t EnvOr(const char* name, int64_t fallback) {
  const char* env = std::getenv(name);
  return env != nullptr && std::atoll(env) > 0 ? std::atoll(env) : fallback;
}
const int64_t kMemoryBudget =  // DP + bound + search
    EnvOr("KPLAN_MAP_BENCH_MAX_MB", 2048) << 20;
const int64_t kMaxNodes = EnvOr("KPLAN_MAP_BENCH_MAX_NODES", 20'000'000);
constexpr absl::Duration kDeadline = absl::Seconds(30);
constexpr int kPaths = 10;

std::string SharedDir() {
  const char* env = std::getenv("KPLAN_SHARED_DIR");
  return env != nullptr ? env : KPLAN_SHARED_DIR;
}

std::shared_ptr<const CtmTable> B4() {
  static const auto* t = [] {
    absl::StatusOr<CtmTable> table =
        LoadCtmTable(SharedDir() + "/ctm/ctm-b4-d12.tsv");
    return new std::shared_ptr<const CtmTable>(
        table.ok() ? std::make_shared<const CtmTable>(*std::move(table))
                   : nullptr);
  }();
  return *t;
}

// Peak RSS since the last ResetPeakRss() (Linux; 0 elsewhere).
void ResetPeakRss() { std::ofstream("/proc/self/clear_refs") << "5"; }
double PeakRssMb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    long kb = 0;
    if (std::sscanf(line.c_str(), "VmHWM: %ld kB", &kb) == 1) return kb / 1e3;
  }
  return 0;
}

// The map kinds measured: maze (corridors 1 wide: a unique shortest path),
// maze-w3 (corridors 3 wide), rooms (15 x 15, 1-2 doors per wall), random
// (20% blocked), open (no obstacles).
struct Kind {
  const char* name;
  mapgen::MapKind kind;
  int corridor_width;
};
constexpr Kind kKinds[] = {{"maze", mapgen::MapKind::kMaze, 1},
                           {"maze-w3", mapgen::MapKind::kMaze, 3},
                           {"rooms", mapgen::MapKind::kRooms, 1},
                           {"random", mapgen::MapKind::kRandom, 1},
                           {"open", mapgen::MapKind::kOpen, 1}};
constexpr int kNumKinds = sizeof(kKinds) / sizeof(kKinds[0]);

struct Instance {
  std::string name;  // "rooms/256/d400"
  GridSpec spec;
  int d = 0;
  std::shared_ptr<const Automaton> automaton;
  std::string error;  // non-empty: the instance could not be made
};

// Built once per (kind, size, target moves); the automaton's tables are
// small (|S| * 4 entries), the DP is not cached.
const Instance& GetInstance(int kind, int size, int moves) {
  static auto* cache = new std::map<std::tuple<int, int, int>, Instance>;
  auto [it, inserted] = cache->try_emplace({kind, size, moves});
  Instance& in = it->second;
  if (!inserted) return in;
  in.name = absl::StrFormat("%s/%d/d%d", kKinds[kind].name, size, moves);
  mapgen::MapOptions o;
  o.kind = kKinds[kind].kind;
  o.corridor_width = kKinds[kind].corridor_width;
  o.width = o.height = size;
  o.seed = 1;
  absl::StatusOr<GridMap> map = mapgen::GenerateMap(o);
  if (!map.ok()) {
    in.error = std::string(map.status().message());
    return in;
  }
  absl::StatusOr<mapgen::MapProblem> p =
      mapgen::ProblemAtDistance(*map, moves, 1);
  if (!p.ok()) {
    in.error = std::string(p.status().message());
    return in;
  }
  in.spec.width = in.spec.height = size;
  in.spec.actions = GridActions::kFour;
  in.spec.start = p->start;
  in.spec.goals = {p->goal};
  in.spec.obstacles = map->obstacles;
  absl::StatusOr<int> d = ShortestPathMoves(in.spec);
  if (!d.ok()) {
    in.error = std::string(d.status().message());
    return in;
  }
  in.d = *d;
  in.spec.horizon = in.d - 1;
  absl::StatusOr<Automaton> m = MakeGridWorld(in.spec);
  if (!m.ok()) {
    in.error = std::string(m.status().message());
    return in;
  }
  in.automaton = std::make_shared<const Automaton>(*std::move(m));
  return in;
}

void InstanceCounters(benchmark::State& state, const Instance& in) {
  state.counters["d"] = in.d;
  state.counters["T"] = in.spec.horizon;
  state.counters["states"] = in.automaton->num_states();
}

// The DP under the memory budget as COPS needs it (masks and V_0, as the
// server's Cops solves it); null (with the reason in `why`) if it does not
// fit or fails.
std::shared_ptr<const DpSolution> SolveDp(const Automaton& m, double* seconds,
                                          std::string* why) {
  WorkBudget budget(WorkLimits{.max_memory_bytes = kMemoryBudget});
  const absl::Time t0 = absl::Now();
  absl::StatusOr<DpSolution> dp =
      DpSolution::Solve(m, DpOptions{.keep_all_values = false}, &budget);
  *seconds = absl::ToDoubleSeconds(absl::Now() - t0);
  if (!dp.ok()) {
    *why = absl::StrFormat(
        "DP needs %.0f MB > budget %.0f MB",
        DpSolution::BytesFor(m.num_states(), m.horizon(), m.num_actions(),
                             /*keep_all_values=*/false) /
            1e6,
        kMemoryBudget / 1e6);
    return nullptr;
  }
  return std::make_shared<const DpSolution>(*std::move(dp));
}

void BM_MapDp(benchmark::State& state, int kind, int size, int moves) {
  const Instance& in = GetInstance(kind, size, moves);
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  ResetPeakRss();
  double seconds = 0, log2_paths = 0;
  int64_t bytes = 0;
  std::string why;
  for (auto _ : state) {
    std::shared_ptr<const DpSolution> dp =
        SolveDp(*in.automaton, &seconds, &why);
    if (dp == nullptr) continue;  // one iteration: ends the loop
    bytes = static_cast<int64_t>(dp->bytes());
    log2_paths =
        CountOptimalSequences(*in.automaton, *dp, in.automaton->start_state())
            .log2;
  }
  InstanceCounters(state, in);
  state.counters["dp_s"] = seconds;
  state.counters["dp_MB"] = bytes / 1e6;
  state.counters["log2_paths"] = log2_paths;
  state.counters["rss_MB"] = PeakRssMb();
  state.SetLabel(why.empty() ? in.name : in.name + " " + why);
}

void RunCops(benchmark::State& state, SearchMode mode, int kind, int size,
             int moves) {
  const Instance& in = GetInstance(kind, size, moves);
  auto table = B4();
  if (table == nullptr) {
    state.SkipWithError("shared ctm/ctm-b4-d12.tsv not found");
    return;
  }
  if (!in.error.empty()) {
    state.SkipWithError(in.error.c_str());
    return;
  }
  ResetPeakRss();
  double dp_s = 0, first_s = 0, tenth_s = 0, k_first = 0;
  int64_t first_nodes = 0, tenth_nodes = 0, dp_bytes = 0, bound_bytes = 0;
  SearchStats stats;
  size_t bytes_per_node = 0;
  std::string why;
  for (auto _ : state) {
    std::shared_ptr<const DpSolution> dp = SolveDp(*in.automaton, &dp_s, &why);
    if (dp == nullptr) continue;  // one iteration: ends the loop
    dp_bytes = static_cast<int64_t>(dp->bytes());
    SearchOptions o;
    o.mode = mode;
    SearchCaches caches;
    caches.dp = dp;
    if (mode != SearchMode::kCopsPaper) {
      caches.bound = std::make_shared<const CompletionBound>(
          *CompletionBound::Create(table, o.bdm, in.automaton->steps()));
      bound_bytes = static_cast<int64_t>(caches.bound->bytes());
    }
    o.max_results = kPaths;
    WorkBudget budget(WorkLimits{.deadline = absl::Now() + kDeadline,
                                 .max_memory_bytes = std::max<int64_t>(
                                     kMemoryBudget - dp_bytes - bound_bytes, 1),
                                 .max_nodes = kMaxNodes});
    absl::StatusOr<std::unique_ptr<PlanSearch>> search =
        PlanSearch::Create(in.automaton, table, o, caches, &budget);
    if (!search.ok()) {
      why = std::string(search.status().message());
      continue;
    }
    bytes_per_node = (*search)->bytes_per_node();
    while (std::optional<PlanResult> r = (*search)->Next()) {
      if (r->rank == 1) {
        first_s = absl::ToDoubleSeconds(r->elapsed);
        first_nodes = r->nodes_expanded;
        k_first = r->complexity;
      }
      if (r->rank == kPaths) {
        tenth_s = absl::ToDoubleSeconds(r->elapsed);
        tenth_nodes = r->nodes_expanded;
      }
    }
    stats = (*search)->stats();
    why = "stop=" + std::string(StopReasonName((*search)->stop_reason()));
  }
  InstanceCounters(state, in);
  const double total_mb = (dp_bytes + bound_bytes + stats.memory_bytes) / 1e6;
  state.counters["dp_s"] = dp_s;
  state.counters["dp_MB"] = dp_bytes / 1e6;
  state.counters["first_s"] = first_s;
  state.counters["first_nodes"] = static_cast<double>(first_nodes);
  state.counters["tenth_s"] = tenth_s;
  state.counters["tenth_nodes"] = static_cast<double>(tenth_nodes);
  state.counters["results"] = static_cast<double>(stats.results);
  state.counters["nodes"] = static_cast<double>(stats.nodes_expanded);
  const double search_s = absl::ToDoubleSeconds(stats.elapsed);
  state.counters["nodes/s"] =
      search_s > 0 ? stats.nodes_expanded / search_s : 0.0;
  state.counters["B/node"] = static_cast<double>(bytes_per_node);
  state.counters["peak_MB"] = stats.memory_bytes / 1e6;
  state.counters["total_MB"] = total_mb;
  state.counters["rss_MB"] = PeakRssMb();
  state.counters["K_first"] = k_first;
  state.counters["goal"] =
      stats.results >= 1 && dp_s + first_s <= 10 && total_mb <= 2e3 ? 1 : 0;
  state.SetLabel(in.name + " " + why);
}

void BM_MapCopsPaper(benchmark::State& state, int kind, int size, int moves) {
  RunCops(state, SearchMode::kCopsPaper, kind, size, moves);
}
void BM_MapCopsExact(benchmark::State& state, int kind, int size, int moves) {
  RunCops(state, SearchMode::kCopsExact, kind, size, moves);
}

// Rows: size and target moves, for every map kind. Registered as
// BM_<what>/<kind>/<size>/d<moves> (e.g. BM_MapCopsPaper/rooms/256/d400),
// one iteration each (a run is seconds long and ends on its budgets).
constexpr int kRows[][2] = {{64, 100},  {128, 200}, {256, 50},
                            {256, 100}, {256, 150}, {256, 200},
                            {256, 400}, {512, 400}, {512, 1000}};

void Register(const char* what, void (*fn)(benchmark::State&, int, int, int)) {
  for (int kind = 0; kind < kNumKinds; ++kind) {
    for (const auto& [size, moves] : kRows) {
      benchmark::RegisterBenchmark(
          absl::StrFormat("%s/%s/%d/d%d", what, kKinds[kind].name, size, moves)
              .c_str(),
          fn, kind, size, moves)
          ->Iterations(1)
          ->Unit(benchmark::kSecond)
          ->UseRealTime();
    }
  }
}

}  // namespace
}  // namespace kplan

int main(int argc, char** argv) {
  kplan::Register("BM_MapDp", kplan::BM_MapDp);
  kplan::Register("BM_MapCopsPaper", kplan::BM_MapCopsPaper);
  kplan::Register("BM_MapCopsExact", kplan::BM_MapCopsExact);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
