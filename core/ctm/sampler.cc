#include "core/ctm/sampler.h"

#include <algorithm>

#include "core/ctm/random.h"

namespace kplan::ctm {

Sampler::Sampler(const MachineSpace& space, const Options& options)
    : space_(space),
      options_(options),
      simulator_(space, options.step_limit, options.filters) {
  table_.fill(Transition{});
  for (int c = 0; c < space_.choices(); ++c) {
    decoded_.push_back(space_.Decode(c));
  }
}

template <int kEntries>
uint64_t Sampler::RunMachines(uint64_t chunk, uint64_t count,
                              OutputCounts& counts) {
  // A local generator: its state stays in registers.
  Rng rng(options_.seed, chunk);
  // A compile-time entry count unrolls the draws of a machine completely.
  const int entries = kEntries > 0 ? kEntries : space_.entries();
  const uint32_t choices = static_cast<uint32_t>(space_.choices());
  const Transition* decoded = decoded_.data();
  uint64_t halting = 0;
  for (uint64_t i = 0; i < count; ++i) {
    for (int e = 0; e < entries; ++e) {
      table_[e] = decoded[rng.Below(choices)];
    }
    const Simulator::Result r = simulator_.Run(table_);
    if (!r.halted) continue;
    ++halting;
    counts.Record(r.output.data(), static_cast<int>(r.output.size()), 1,
                  options_.mirror);
  }
  return halting;
}

uint64_t Sampler::RunChunk(uint64_t chunk, uint64_t samples,
                           OutputCounts& counts) {
  const uint64_t begin = chunk * kChunkSize;
  if (begin >= samples) return 0;
  const uint64_t count = std::min(kChunkSize, samples - begin);
  uint64_t halting = 0;
  switch (space_.entries()) {
    case 16:  // (4,4), (2,8), (8,2)
      halting = RunMachines<16>(chunk, count, counts);
      break;
    case 20:  // (4,5), (5,4)
      halting = RunMachines<20>(chunk, count, counts);
      break;
    default:
      halting = RunMachines<0>(chunk, count, counts);
      break;
  }
  counts.AddMachines(count);
  counts.AddHaltingMachines(halting);
  return count;
}

}  // namespace kplan::ctm
