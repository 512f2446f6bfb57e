// Sampler: runs machines drawn uniformly from an (n, m) space.
//
// Samples are split into fixed chunks of kChunkSize; chunk c draws its
// machines from Rng(seed, c) alone, so the counts of any set of chunks are
// the same whichever thread ran which chunk, and a run's result depends only
// on (space, step limit, seed, sample count). Each machine's n*m entries are
// drawn independently and uniformly from the 2nm + m choices.
//
// With `mirror`, each halting output is also recorded reversed (the output
// of the machine with L and R swapped, which is equally likely), halving the
// variance of the L/R symmetry that D has exactly.
//
// Not thread-safe: one Sampler per thread.
#ifndef KPLAN_CORE_CTM_SAMPLER_H_
#define KPLAN_CORE_CTM_SAMPLER_H_

#include <cstdint>
#include <vector>

#include "core/ctm/machine.h"
#include "core/ctm/output_counts.h"
#include "core/ctm/simulator.h"

namespace kplan::ctm {

class Sampler {
 public:
  static constexpr uint64_t kChunkSize = uint64_t{1} << 16;

  struct Options {
    uint64_t step_limit = 0;  // REQUIRES: >= 1
    uint64_t seed = 0;
    bool mirror = true;
    bool filters = true;
  };

  Sampler(const MachineSpace& space, const Options& options);

  // Number of chunks for `samples` machines.
  static uint64_t Chunks(uint64_t samples) {
    return (samples + kChunkSize - 1) / kChunkSize;
  }

  // Runs chunk `chunk` of a run of `samples` machines into `counts`; returns
  // the number of machines run.
  uint64_t RunChunk(uint64_t chunk, uint64_t samples, OutputCounts& counts);

  uint64_t steps() const { return simulator_.total_steps(); }

 private:
  // Draws and runs the first `count` machines of chunk `chunk`; returns how
  // many halted. kEntries is space_.entries(), or 0 to read it at run time.
  template <int kEntries>
  uint64_t RunMachines(uint64_t chunk, uint64_t count, OutputCounts& counts);

  MachineSpace space_;
  Options options_;
  Simulator simulator_;
  TransitionTable table_;
  std::vector<Transition> decoded_;  // choice -> transition
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_SAMPLER_H_
