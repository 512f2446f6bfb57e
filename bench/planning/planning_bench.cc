// Planning benchmarks: COPS (paper and exact modes) on the paper's rooms,
// node expansion rate, SCAP on Evaluation 2, and the Psi solver.
//
// Tables: ctm-b4-d12 from the shared data (KPLAN_SHARED_DIR) for the
// 4-action rooms; for the 5-action SCAP rooms a 5-symbol table from
// KPLAN_CTM_B5 (a .kctm/.tsv path) if set, else a synthetic seeded table of
// the same shape (timings only; the values are not CTM).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "core/automaton/grid_world.h"
#include "core/complexity/ctm_table_io.h"
#include "core/planning/admissible_set.h"
#include "core/planning/plan_search.h"
#include "core/planning/scap.h"
#include "core/planning/stage_classes.h"

namespace kplan {
namespace {

std::string SharedDir() {
  const char* env = std::getenv("KPLAN_SHARED_DIR");
  return env != nullptr ? env : KPLAN_SHARED_DIR;
}

std::shared_ptr<const CtmTable> LoadOrNull(const std::string& path) {
  absl::StatusOr<CtmTable> t = LoadCtmTable(path);
  if (!t.ok()) return nullptr;
  return std::make_shared<const CtmTable>(*std::move(t));
}

std::shared_ptr<const CtmTable> B4() {
  static const auto* t = new std::shared_ptr<const CtmTable>(
      LoadOrNull(SharedDir() + "/ctm/ctm-b4-d12.tsv"));
  return *t;
}

std::shared_ptr<const CtmTable> Synthetic(int alphabet, int max_length) {
  auto index = NormalizedIndex::Create(alphabet, max_length);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> jitter(0.0, 6.0);
  std::vector<std::vector<double>> values(max_length);
  for (int n = 1; n <= max_length; ++n) {
    values[n - 1].resize(index->Size(n));
    for (double& v : values[n - 1]) v = 2.2 * n + 3 + jitter(rng);
    values[n - 1][0] = 2.2 * n;  // the constant string is simplest
  }
  auto t = CtmTable::FromValues("synthetic-b" + std::to_string(alphabet),
                                alphabet, std::move(values), {});
  return std::make_shared<const CtmTable>(*std::move(t));
}

std::shared_ptr<const CtmTable> B5() {
  static const auto* t = [] {
    const char* env = std::getenv("KPLAN_CTM_B5");
    std::shared_ptr<const CtmTable> table;
    if (env != nullptr) table = LoadOrNull(env);
    if (table == nullptr) table = Synthetic(5, 12);
    return new std::shared_ptr<const CtmTable>(table);
  }();
  return *t;
}

std::shared_ptr<const Automaton> Grid(const GridSpec& spec) {
  return std::make_shared<const Automaton>(*MakeGridWorld(spec));
}

// kplan's own 5-symbol table, shipped in data/ctm (4 actions use 4 of its
// symbols, as in the paper's setting of a 5-symbol table).
std::shared_ptr<const CtmTable> KplanB5() {
  static const auto* t = new std::shared_ptr<const CtmTable>(LoadOrNull(
      std::string(KPLAN_SOURCE_DIR) + "/data/ctm/kplan-b5-d12.kctm"));
  return *t;
}

// warm: the searches take their memory from a ChunkPool that an untimed
// first search filled, as a server's do; otherwise every search maps and
// faults in fresh pages.
void RunSearch(benchmark::State& state, SearchMode mode, int n, double beta = 0,
               bool kplan_b5 = false, bool warm = false) {
  auto table = kplan_b5 ? KplanB5() : B4();
  if (table == nullptr) {
    state.SkipWithError(kplan_b5 ? "data/ctm/kplan-b5-d12.kctm not found"
                                 : "shared ctm-b4-d12.tsv not found");
    return;
  }
  auto m = Grid(Eval1(n, GridActions::kFour));
  auto dp = std::make_shared<const DpSolution>(*DpSolution::Solve(*m));
  SearchOptions o;
  o.mode = mode;
  o.beta = beta;
  o.max_results = 30;
  SearchCaches caches;
  caches.dp = dp;
  if (mode != SearchMode::kCopsPaper) {
    caches.bound = std::make_shared<const CompletionBound>(
        *CompletionBound::Create(table, o.bdm, m->steps()));
  }
  if (warm) {
    caches.chunk_pool = std::make_shared<ChunkPool>(size_t{1} << 30);
    auto search = *PlanSearch::Create(m, table, o, caches);
    while (search->Next()) {
    }
  }
  int64_t nodes = 0, results = 0, memory = 0;
  double first = 0, last = 0, max = 0;
  for (auto _ : state) {
    auto search = *PlanSearch::Create(m, table, o, caches);
    while (auto r = search->Next()) {
      if (r->rank == 1) first = r->complexity;
      last = r->complexity;
      max = r->rank == 1 ? last : std::max(max, last);
    }
    const SearchStats s = search->stats();
    nodes += s.nodes_expanded;
    results = s.results;
    memory = s.memory_bytes;
  }
  state.counters["nodes/s"] = benchmark::Counter(static_cast<double>(nodes),
                                                 benchmark::Counter::kIsRate);
  state.counters["ns/node"] = benchmark::Counter(
      static_cast<double>(nodes) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["nodes"] = static_cast<double>(nodes) / state.iterations();
  state.counters["results"] = static_cast<double>(results);
  state.counters["memory_MB"] = memory / 1e6;
  state.counters["K_first"] = first;
  state.counters["K_last"] = last;
  state.counters["K_max"] = max;
}

void BM_CopsPaper(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsPaper, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_CopsPaper)
    ->Arg(10)
    ->Arg(20)
    ->Arg(60)
    ->Unit(benchmark::kMillisecond);

void BM_CopsExact(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsExact, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_CopsExact)
    ->Arg(10)
    ->Arg(20)
    ->Arg(60)
    ->Unit(benchmark::kMillisecond);

// Warm: memory from a pool that earlier searches filled (a server's state).
void BM_CopsPaperWarm(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsPaper, static_cast<int>(state.range(0)), 0,
            false, true);
}
BENCHMARK(BM_CopsPaperWarm)->Arg(60)->Unit(benchmark::kMillisecond)->MinTime(2);

void BM_CopsExactWarm(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsExact, static_cast<int>(state.range(0)), 0,
            false, true);
}
BENCHMARK(BM_CopsExactWarm)->Arg(60)->Unit(benchmark::kMillisecond);

// eval1(60) with kplan-b5-d12: paper mode and the certified order.
void BM_CopsPaperKplanB5(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsPaper, static_cast<int>(state.range(0)), 0,
            true);
}
BENCHMARK(BM_CopsPaperKplanB5)->Arg(60)->Unit(benchmark::kMillisecond);

void BM_CopsExactKplanB5(benchmark::State& state) {
  RunSearch(state, SearchMode::kCopsExact, static_cast<int>(state.range(0)), 0,
            true);
}
BENCHMARK(BM_CopsExactKplanB5)->Arg(60)->Unit(benchmark::kMillisecond);

void BM_Psi(benchmark::State& state) {
  RunSearch(state, SearchMode::kPsi, 10, state.range(0) / 1000.0);
}
// beta = 0.001, 0.1, 1 (x1000 in the argument)
BENCHMARK(BM_Psi)->Arg(1)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

// Stage classes of length 12 (built once per table: the cacheable object).
const StageClasses* Classes(bool b4) {
  auto make = [](std::shared_ptr<const CtmTable> table, int m) {
    auto est = *BdmEstimator::Create(std::move(table), BdmConfig{});
    return new StageClasses(*StageClasses::Create(est, m, 12));
  };
  if (b4) {
    static const StageClasses* c4 = make(B4(), 4);
    return c4;
  }
  static const StageClasses* c5 = make(B5(), 5);
  return c5;
}

// SCAP hard on Evaluation 2: l = 12, K = 9, limits admitting 5, ~1e3, ~1e5
// sequences per stage, and L = infinity (argument 0).
void RunScap(benchmark::State& state, const GridSpec& spec) {
  const bool b4 = spec.actions == GridActions::kFour;
  auto table = b4 ? B4() : B5();
  if (table == nullptr) {
    state.SkipWithError("shared ctm-b4-d12.tsv not found");
    return;
  }
  auto m = Grid(spec);
  const BdmConfig config;  // recursive, 12, 2
  const StageClasses* classes = Classes(b4);
  const uint64_t count = static_cast<uint64_t>(state.range(0));
  const double limit = count == 0 ? std::numeric_limits<double>::infinity()
                                  : classes->LimitForCount(count);
  auto set = *AdmissibleSet::FromClasses(*classes, limit);
  const AdmissibleSet* sets[] = {&set};
  double v0 = 0;
  for (auto _ : state) {
    auto sol = *ScapSolver::SolveHard(*m, 12, sets);
    v0 = sol.Value(0, m->start_state());
  }
  state.counters["set_size"] = static_cast<double>(set.size());
  state.counters["L"] = limit;
  state.counters["V0_start"] = v0;
}

void BM_ScapCorner(benchmark::State& state) { RunScap(state, Eval2Corner()); }
void BM_ScapCenter(benchmark::State& state) { RunScap(state, Eval2Center()); }
BENCHMARK(BM_ScapCorner)
    ->ArgsProduct({{5, 1000, 100000, 0}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScapCenter)
    ->ArgsProduct({{5, 1000, 100000, 0}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same rooms with four actions and the published alphabet-4 table.
void BM_ScapCornerB4(benchmark::State& state) {
  RunScap(state, Eval2Corner(GridActions::kFour));
}
void BM_ScapCenterB4(benchmark::State& state) {
  RunScap(state, Eval2Center(GridActions::kFour));
}
BENCHMARK(BM_ScapCornerB4)
    ->ArgsProduct({{4, 1000, 100000, 0}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ScapCenterB4)
    ->ArgsProduct({{4, 1000, 100000, 0}})
    ->Unit(benchmark::kMillisecond);

// SCAP soft on Evaluation 2 (5 actions): beta = argument / 1000 per stage.
void BM_ScapSoftCorner(benchmark::State& state) {
  auto m = Grid(Eval2Corner());
  const double betas[] = {state.range(0) / 1000.0};
  double v0 = 0;
  for (auto _ : state) {
    auto sol = *ScapSolver::SolveSoft(*m, 12, B5(), BdmConfig{}, betas);
    v0 = sol.Value(0, m->start_state());
  }
  state.counters["V0_start"] = v0;
}
BENCHMARK(BM_ScapSoftCorner)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond);

void BM_StageClasses(benchmark::State& state) {
  auto est = *BdmEstimator::Create(B5(), BdmConfig{});
  for (auto _ : state) {
    auto c = StageClasses::Create(est, 5, 12);
    benchmark::DoNotOptimize(c->size());
  }
}
BENCHMARK(BM_StageClasses)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kplan

BENCHMARK_MAIN();
