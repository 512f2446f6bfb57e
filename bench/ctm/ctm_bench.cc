// Throughput of the CTM engine: simulated machine steps per second and
// machines per second, for exhaustive (4,2) and sampled (4,5) runs.
#include <cstdint>

#include "benchmark/benchmark.h"
#include "core/ctm/ctm_builder.h"
#include "core/ctm/machine.h"
#include "core/ctm/output_counts.h"
#include "core/ctm/sampler.h"
#include "core/ctm/tree_enumerator.h"

namespace kplan::ctm {
namespace {

void SetRates(benchmark::State& state, uint64_t steps, uint64_t machines) {
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(steps),
                                                 benchmark::Counter::kIsRate);
  state.counters["machines/s"] = benchmark::Counter(
      static_cast<double>(machines), benchmark::Counter::kIsRate);
}

// One thread, the whole (4,2) space (step limit 107) by tree enumeration.
void BM_ExhaustiveFourTwo(benchmark::State& state) {
  const MachineSpace space = *MachineSpace::Create(4, 2);
  uint64_t steps = 0, machines = 0;
  for (auto _ : state) {
    OutputCounts counts = *OutputCounts::Create(2, 12);
    TreeEnumerator e(space, {107, true, true, true});
    e.ExploreRoot(counts, -1, nullptr);
    steps += e.steps();
    machines += counts.machines();
    benchmark::DoNotOptimize(counts.halting_weight());
  }
  SetRates(state, steps, machines);
}
BENCHMARK(BM_ExhaustiveFourTwo)->Unit(benchmark::kMillisecond);

// One thread, uniformly sampled machines, step limit 2000; arg 0 runs the
// plain simulator (no non-halting filters), arg 1 the filtered one.
void BM_SampledChunk(benchmark::State& state, int n, int m) {
  const MachineSpace space = *MachineSpace::Create(n, m);
  const bool filters = state.range(0) != 0;
  Sampler sampler(space, {2000, 1, true, filters});
  OutputCounts counts = *OutputCounts::Create(m, 12);
  uint64_t chunk = 0;
  for (auto _ : state) {
    sampler.RunChunk(chunk++, uint64_t{1} << 40, counts);
  }
  SetRates(state, sampler.steps(), counts.machines());
}
BENCHMARK_CAPTURE(BM_SampledChunk, FourFour, 4, 4)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SampledChunk, FourFive, 4, 5)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// The whole builder on 2 threads: sampled (4,5), 2^22 machines.
void BM_BuildSampledFourFive(benchmark::State& state) {
  uint64_t steps = 0, machines = 0;
  for (auto _ : state) {
    BuildOptions o;
    o.states = 4;
    o.symbols = 5;
    o.samples = uint64_t{1} << 22;
    o.step_limit = 2000;
    o.threads = 2;
    BuildResult r = *BuildCtm(o);
    steps += r.steps;
    machines += r.counts.machines();
  }
  SetRates(state, steps, machines);
}
BENCHMARK(BM_BuildSampledFourFive)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace kplan::ctm

BENCHMARK_MAIN();
