// Benchmarks of the complexity engine: batch BDM, incremental extension,
// table lookup and table loading. Figures go to docs/performance.md.
#include <filesystem>
#include <random>

#include "benchmark/benchmark.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table_io.h"
#include "core/complexity/incremental_bdm.h"
#include "core/complexity/lz76.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

std::shared_ptr<const CtmTable> FiveSymbolTable() {
  static auto table = testing::MakeTestTable(5, 12, 9);
  return table;
}

std::vector<Symbol> RandomSymbols(int m, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, m - 1);
  std::vector<Symbol> s(n);
  for (Symbol& c : s) c = static_cast<Symbol>(d(rng));
  return s;
}

// The paper's setting: a 120-symbol plan over 5 actions, block 12.
void BM_BatchBdm120(benchmark::State& state) {
  auto e = BdmEstimator::Create(FiveSymbolTable(),
                                {Partition::kRecursive, 12, 2, 1});
  const auto seq = RandomSymbols(5, 120, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(e->EstimateUnchecked(seq));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BatchBdm120);

void BM_BatchBdmCorrelated120(benchmark::State& state) {
  auto e = BdmEstimator::Create(FiveSymbolTable(),
                                {Partition::kCorrelated, 12, 2, 1});
  const auto seq = RandomSymbols(5, 120, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(e->EstimateUnchecked(seq));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BatchBdmCorrelated120);

// One Extend() + Cost() per iteration, walking a 120-symbol plan and
// starting over (the chain is cleared so memory stays bounded).
void BM_IncrementalExtendAndCost(benchmark::State& state) {
  auto inc = IncrementalBdm::Create(FiveSymbolTable(),
                                    {Partition::kRecursive, 12, 2, 1});
  const auto seq = RandomSymbols(5, 120, 2);
  inc->ReserveBlocks(64);
  BdmPrefix p = inc->Empty();
  size_t i = 0;
  for (auto _ : state) {
    p = inc->Extend(p, seq[i]);
    benchmark::DoNotOptimize(inc->Cost(p));
    if (++i == seq.size()) {
      i = 0;
      inc->Clear();
      p = inc->Empty();
    }
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IncrementalExtendAndCost);

void BM_TableLookup12(benchmark::State& state) {
  auto table = FiveSymbolTable();
  const auto seq = RandomSymbols(5, 12 * 64, 3);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        table->Lookup(absl::MakeConstSpan(seq.data() + 12 * i, 12)));
    i = (i + 1) % 64;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TableLookup12);

void BM_Lz76_120(benchmark::State& state) {
  const auto seq = RandomSymbols(5, 120, 4);
  for (auto _ : state) benchmark::DoNotOptimize(Lz76Complexity(seq));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Lz76_120);

// Loading a binary table of about a million rows (alphabet 4, lengths
// 1..12: 1,001,603 strings) from a file in the page cache.
void BM_LoadBinaryTable1M(benchmark::State& state) {
  auto table = testing::MakeTestTable(4, 12, 5);
  const std::string path =
      (std::filesystem::temp_directory_path() / "kplan-bench-b4.kctm").string();
  if (!WriteCtmTable(*table, path).ok()) {
    state.SkipWithError("cannot write table");
    return;
  }
  for (auto _ : state) {
    auto loaded = LoadCtmTable(path);
    if (!loaded.ok()) state.SkipWithError("load failed");
    benchmark::DoNotOptimize(loaded->rows());
  }
  state.counters["rows"] = static_cast<double>(table->rows());
  std::filesystem::remove(path);
}
BENCHMARK(BM_LoadBinaryTable1M)->Unit(benchmark::kMillisecond);

// The published alphabet-4 table as TSV, when the shared data is present.
void BM_LoadPublishedTsvTable(benchmark::State& state) {
  const std::string dir = testing::SharedDir();
  if (dir.empty()) {
    state.SkipWithError("shared reference data not found");
    return;
  }
  for (auto _ : state) {
    auto loaded = LoadCtmTable(dir + "/ctm/ctm-b4-d12.tsv");
    if (!loaded.ok()) state.SkipWithError("load failed");
    benchmark::DoNotOptimize(loaded->rows());
  }
}
BENCHMARK(BM_LoadPublishedTsvTable)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace kplan

BENCHMARK_MAIN();
