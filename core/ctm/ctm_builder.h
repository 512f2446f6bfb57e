// BuildCtm: computes the output distribution of an (n, m) Turing machine
// space, exhaustively or by uniform sampling, on several threads.
//
// Work is cut into units independent of the thread count (exhaustive:
// subtrees at a fixed branching depth; sampled: fixed chunks of machines,
// each with its own random stream), each thread accumulates its own counts,
// and integer counts are summed at the end, so a complete run gives the same
// counts for any number of threads.
//
// A sampled run covers machines [first_sample, first_sample + samples) of
// the seed's stream, or the shard_index-th of shard_count contiguous parts
// of it (split at chunk boundaries), so that the shards' counts add up to
// the whole run's. It can continue from counts of an earlier, stopped run of
// the same range (resume), and hands its counts to `checkpoint` every
// checkpoint_interval.
//
// A run stops early, at a unit boundary, when *cancel becomes true or the
// time budget is spent; the result is then a valid partial distribution whose
// provenance records the machines actually run (complete == false): for a
// sampled run a prefix of its range, so it equals a complete run of that
// prefix. Progress is reported from the calling thread.
//
// BuildCtm() is thread-compatible: concurrent calls share nothing.
#ifndef KPLAN_CORE_CTM_CTM_BUILDER_H_
#define KPLAN_CORE_CTM_CTM_BUILDER_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table.h"
#include "core/ctm/output_counts.h"

namespace kplan::ctm {

struct BuildProgress {
  double fraction = 0;    // of the planned work done, 0..1
  uint64_t machines = 0;  // machines accounted for so far
  uint64_t halting = 0;   // of which halted
  double elapsed_s = 0;
  double machines_per_s = 0;
  double eta_s = 0;         // remaining time at the current rate
  uint64_t units_done = 0;  // work units (subtrees or chunks) finished
  uint64_t units_total = 0;
};

struct BuildOptions {
  int states = 0;
  int symbols = 0;
  bool exhaustive = false;
  uint64_t samples = 0;       // sampled runs: machines to draw
  uint64_t first_sample = 0;  // ... from this one on (a chunk multiple)
  int shard_index = 0;        // this part of the range ...
  int shard_count = 1;        // ... of this many
  uint64_t step_limit = 0;    // 0: DefaultStepLimit(states, symbols)
  int max_length = 12;        // longer outputs count as halting, unrecorded
  uint64_t seed = 1;
  int threads = 0;  // 0: std::thread::hardware_concurrency()
  // Exhaustive reductions and non-halting filters (all exact; off only to
  // validate them).
  bool mirror = true;
  bool relabel = true;
  bool filters = true;
  bool track_strings = false;  // keep exact per-string counts (small runs)
  absl::Duration time_budget = absl::InfiniteDuration();
  const std::atomic<bool>* cancel = nullptr;  // may be set from any thread
  std::function<void(const BuildProgress&)> progress;
  absl::Duration progress_interval = absl::Seconds(1);
  // Sampled runs: counts of this run's range done so far (a prefix of it,
  // from the same space, step limit, lengths, mirroring and seed), to go on
  // from; see CheckResume.
  const CtmCounts* resume = nullptr;
  // Sampled runs: called from the calling thread with the counts of the
  // prefix done so far, every checkpoint_interval (and never after the
  // last unit). A non-OK status stops the run with that error.
  std::function<absl::Status(const CtmCounts&)> checkpoint;
  absl::Duration checkpoint_interval = absl::Minutes(5);
};

struct BuildResult {
  OutputCounts counts;
  bool complete = false;
  uint64_t steps = 0;  // transitions simulated
  double seconds = 0;
  int threads = 0;
  CtmProvenance provenance;
};

// The step limit used when none is given: the busy-beaver step counts where
// they are known and small ((2,2) 6, (3,2) 21, (4,2) 107, (2,3) 38), 500 for
// (5,2) as in the published tables, else 2000.
uint64_t DefaultStepLimit(int states, int symbols);

// The kplan-ctm command line that reproduces a build.
std::string BuildCommand(const BuildOptions& options);

// Machines [begin, end) that a sampled run covers (its shard of its range).
// INVALID_ARGUMENT for a range not starting at a chunk boundary, a bad shard
// or more shards than chunks.
absl::StatusOr<CtmSampleRange> SampleRangeOf(const BuildOptions& options);

// The source text of sampled counts: the build command of each range, so
// the shards of a run merged describe themselves as that run.
std::string SampledSource(const CtmProvenance& provenance, int max_length);

// OK if `counts` can be continued by a run with `options`: the same space,
// step limit, lengths and mirroring, and one range of the run's seed that is
// a prefix of the run's range ending at a chunk boundary or at its end.
absl::Status CheckResume(const CtmCounts& counts, const BuildOptions& options);

// INVALID_ARGUMENT for a bad space, an exhaustive space too large for 64-bit
// counts, a sampled run without samples, or bad lengths.
absl::StatusOr<BuildResult> BuildCtm(const BuildOptions& options);

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_CTM_BUILDER_H_
