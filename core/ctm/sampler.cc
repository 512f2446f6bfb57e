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

uint64_t Sampler::RunChunk(uint64_t chunk, uint64_t samples,
                           OutputCounts& counts) {
  const uint64_t begin = chunk * kChunkSize;
  if (begin >= samples) return 0;
  const uint64_t count = std::min(kChunkSize, samples - begin);
  Rng rng(options_.seed, chunk);
  const int entries = space_.entries();
  const uint32_t choices = static_cast<uint32_t>(space_.choices());
  uint64_t halting = 0;
  for (uint64_t i = 0; i < count; ++i) {
    for (int e = 0; e < entries; ++e) {
      table_[e] = decoded_[rng.Below(choices)];
    }
    const Simulator::Result r = simulator_.Run(table_);
    if (!r.halted) continue;
    ++halting;
    counts.Record(r.output.data(), static_cast<int>(r.output.size()), 1,
                  options_.mirror);
  }
  counts.AddMachines(count);
  counts.AddHaltingMachines(halting);
  return count;
}

}  // namespace kplan::ctm
