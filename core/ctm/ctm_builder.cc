#include "core/ctm/ctm_builder.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "absl/numeric/int128.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/machine.h"
#include "core/ctm/sampler.h"
#include "core/ctm/tree_enumerator.h"
#include "core/util/parallel_for.h"

namespace kplan::ctm {
namespace {

// Largest step limit accepted: the tape buffers are 2 * limit + 3 bytes per
// thread (and per branching depth when exhaustive).
constexpr uint64_t kMaxStepLimit = uint64_t{1} << 24;

// Exhaustive runs split the tree at this branching depth (or one less than
// the number of entries): a few hundred tasks for (4,2), enough to balance
// threads, few enough that the root pass is instant.
constexpr int kFrontierDepth = 3;

}  // namespace

uint64_t DefaultStepLimit(int states, int symbols) {
  if (symbols == 2) {
    switch (states) {
      case 1:
        return 1;
      case 2:
        return 6;
      case 3:
        return 21;
      case 4:
        return 107;
      case 5:
        return 500;
    }
  }
  if (states == 2 && symbols == 3) return 38;
  if (states == 1) return 2;
  return 2000;
}

std::string BuildCommand(const BuildOptions& o) {
  std::string cmd = absl::StrFormat("kplan-ctm build --states %d --symbols %d",
                                    o.states, o.symbols);
  const uint64_t steps =
      o.step_limit != 0 ? o.step_limit : DefaultStepLimit(o.states, o.symbols);
  if (o.exhaustive) {
    absl::StrAppend(&cmd, " --exhaustive");
  } else {
    absl::StrAppendFormat(&cmd, " --samples %d", o.samples);
    if (o.first_sample != 0) {
      absl::StrAppendFormat(&cmd, " --first_sample %d", o.first_sample);
    }
    absl::StrAppendFormat(&cmd, " --seed %d", o.seed);
    if (o.shard_count != 1) {
      absl::StrAppendFormat(&cmd, " --shard %d/%d", o.shard_index,
                            o.shard_count);
    }
  }
  absl::StrAppendFormat(&cmd, " --max_steps %d --max_length %d", steps,
                        o.max_length);
  if (!o.mirror) absl::StrAppend(&cmd, " --nomirror");
  if (!o.relabel) absl::StrAppend(&cmd, " --norelabel");
  if (!o.filters) absl::StrAppend(&cmd, " --nofilters");
  return cmd;
}

absl::StatusOr<CtmSampleRange> SampleRangeOf(const BuildOptions& o) {
  const uint64_t chunk = Sampler::kChunkSize;
  if (o.first_sample % chunk != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "first_sample must be a multiple of %d (the chunk size), got %d", chunk,
        o.first_sample));
  }
  if (o.samples > UINT64_MAX - o.first_sample) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "first_sample %d + samples %d overflows", o.first_sample, o.samples));
  }
  const uint64_t chunks = Sampler::Chunks(o.samples);
  if (o.shard_count < 1 || o.shard_index < 0 ||
      o.shard_index >= o.shard_count) {
    return absl::InvalidArgumentError(
        absl::StrFormat("shard must be I/N with 0 <= I < N, got %d/%d",
                        o.shard_index, o.shard_count));
  }
  if (static_cast<uint64_t>(o.shard_count) > chunks) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%d shards of %d samples: the sample has only %d chunks of %d "
        "machines, so use at most %d shards",
        o.shard_count, o.samples, chunks, chunk, chunks));
  }
  // Shard i takes chunks [i*C/N, (i+1)*C/N): contiguous, in order, sizes
  // differing by at most one chunk.
  auto boundary = [&](uint64_t i) {
    return static_cast<uint64_t>(absl::uint128(i) * chunks / o.shard_count);
  };
  const uint64_t end = o.first_sample + o.samples;
  CtmSampleRange range;
  range.seed = o.seed;
  range.begin = o.first_sample + boundary(o.shard_index) * chunk;
  range.end =
      std::min(end, o.first_sample + boundary(o.shard_index + 1) * chunk);
  return range;
}

std::string SampledSource(const CtmProvenance& p, int max_length) {
  std::vector<std::string> parts;
  for (const CtmSampleRange& range : p.sample_ranges) {
    BuildOptions o;
    o.states = p.states;
    o.symbols = p.symbols;
    o.samples = range.end - range.begin;
    o.first_sample = range.begin;
    o.seed = range.seed;
    o.step_limit = p.step_limit;
    o.max_length = max_length;
    o.mirror = p.mirrored;
    parts.push_back(BuildCommand(o));
  }
  std::string source = absl::StrJoin(parts, " + ");
  if (p.mirrored) absl::StrAppend(&source, "; outputs also recorded mirrored");
  return source;
}

absl::Status CheckResume(const CtmCounts& c, const BuildOptions& o) {
  absl::StatusOr<CtmSampleRange> range = SampleRangeOf(o);
  if (!range.ok()) return range.status();
  const CtmProvenance& p = c.provenance;
  const uint64_t step_limit =
      o.step_limit != 0 ? o.step_limit : DefaultStepLimit(o.states, o.symbols);
  auto refuse = [&](absl::string_view why) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot continue from these counts: ", why,
                     " (they hold: ", p.source, ")"));
  };
  if (p.method != "sampled") return refuse("they are not from a sampled run");
  if (p.states != o.states || p.symbols != o.symbols ||
      c.alphabet() != o.symbols) {
    return refuse(absl::StrFormat("they are from (%d,%d) machines, not (%d,%d)",
                                  p.states, p.symbols, o.states, o.symbols));
  }
  if (p.step_limit != step_limit) {
    return refuse(
        absl::StrFormat("step limit %d, not %d", p.step_limit, step_limit));
  }
  if (c.max_length() != o.max_length) {
    return refuse(absl::StrFormat("lengths 1..%d, not 1..%d", c.max_length(),
                                  o.max_length));
  }
  if (p.mirrored != o.mirror) {
    return refuse(p.mirrored ? "their outputs were recorded mirrored"
                             : "their outputs were not recorded mirrored");
  }
  if (p.sample_ranges.size() != 1) {
    return refuse(absl::StrFormat("they hold %d sample ranges, not one",
                                  p.sample_ranges.size()));
  }
  const CtmSampleRange& done = p.sample_ranges[0];
  if (done.seed != range->seed || done.begin != range->begin ||
      done.end > range->end ||
      (done.end != range->end && done.end % Sampler::kChunkSize != 0)) {
    return refuse(absl::StrFormat(
        "they hold machines [%d, %d) of seed %d, which is not a prefix of "
        "this run's machines [%d, %d) of seed %d",
        done.begin, done.end, done.seed, range->begin, range->end,
        range->seed));
  }
  return absl::OkStatus();
}

absl::StatusOr<BuildResult> BuildCtm(const BuildOptions& options) {
  absl::StatusOr<MachineSpace> space =
      MachineSpace::Create(options.states, options.symbols);
  if (!space.ok()) return space.status();
  const uint64_t step_limit =
      options.step_limit != 0
          ? options.step_limit
          : DefaultStepLimit(options.states, options.symbols);
  if (step_limit > kMaxStepLimit) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "max_steps must be <= %d, got %d", kMaxStepLimit, step_limit));
  }
  if (options.exhaustive && !space->FitsInUint64()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "the (%d,%d) space has %d^%d machines, too many to enumerate with "
        "64-bit counts; sample it instead",
        options.states, options.symbols, space->choices(), space->entries()));
  }
  if (options.exhaustive &&
      (options.shard_count != 1 || options.first_sample != 0 ||
       options.resume != nullptr || options.checkpoint)) {
    return absl::InvalidArgumentError(
        "an exhaustive run takes no shard, first sample, resume or "
        "checkpoint: those split samples");
  }
  if (!options.exhaustive && options.samples == 0) {
    return absl::InvalidArgumentError(
        "a sampled run needs samples > 0 (or exhaustive)");
  }
  CtmSampleRange range;
  if (!options.exhaustive) {
    absl::StatusOr<CtmSampleRange> r = SampleRangeOf(options);
    if (!r.ok()) return r.status();
    range = *r;
  }
  absl::StatusOr<OutputCounts> empty = OutputCounts::Create(
      options.symbols, options.max_length, options.track_strings);
  if (!empty.ok()) return empty.status();
  OutputCounts total = *empty;
  uint64_t resumed_end = range.begin;
  if (options.resume != nullptr) {
    if (absl::Status s = CheckResume(*options.resume, options); !s.ok()) {
      return s;
    }
    if (options.track_strings) {
      return absl::InvalidArgumentError(
          "string tracking cannot continue from counts");
    }
    const CtmCounts& c = *options.resume;
    total.AddCounts(c.counts, c.provenance.samples, c.provenance.halting,
                    c.halting_weight, c.too_long_weight);
    resumed_end = c.provenance.sample_ranges[0].end;
  }

  int threads = options.threads;
  if (threads <= 0) {
    threads =
        std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
  const absl::Time start = absl::Now();

  // Units of work, independent of the thread count.
  std::vector<TreeEnumerator::Task> tasks;
  uint64_t root_steps = 0;
  uint64_t first_unit = 0, end_unit = 0;
  double total_work = 0;  // machines
  TreeEnumerator::Options tree_options{step_limit, options.mirror,
                                       options.relabel, options.filters};
  Sampler::Options sample_options{step_limit, options.seed, options.mirror,
                                  options.filters};
  if (options.exhaustive) {
    TreeEnumerator root_enumerator(*space, tree_options);
    root_enumerator.ExploreRoot(
        total, std::min(kFrontierDepth, space->entries() - 1), &tasks);
    root_steps = root_enumerator.steps();
    end_unit = tasks.size();
    total_work = static_cast<double>(space->Power(space->entries()));
  } else {
    first_unit = resumed_end / Sampler::kChunkSize;
    end_unit = Sampler::Chunks(range.end);
    if (resumed_end == range.end) first_unit = end_unit;
    total_work = static_cast<double>(range.end - range.begin);
  }
  const uint64_t machines_before = total.machines();

  std::vector<OutputCounts> partial(threads, *empty);
  std::vector<std::unique_ptr<TreeEnumerator>> enumerators(threads);
  std::vector<std::unique_ptr<Sampler>> samplers(threads);
  for (int t = 0; t < threads; ++t) {
    if (options.exhaustive) {
      enumerators[t] = std::make_unique<TreeEnumerator>(*space, tree_options);
    } else {
      samplers[t] = std::make_unique<Sampler>(*space, sample_options);
    }
  }
  std::atomic<uint64_t> done_units{0};
  std::atomic<uint64_t> done_machines{total.machines()};
  std::atomic<uint64_t> done_halting{total.halting_machines()};
  std::atomic<bool> stop{false};
  auto body = [&](int t, uint64_t u) {
    OutputCounts& counts = partial[t];
    const uint64_t m0 = counts.machines();
    const uint64_t h0 = counts.halting_machines();
    if (options.exhaustive) {
      enumerators[t]->ExploreTask(tasks[u], counts);
    } else {
      samplers[t]->RunChunk(u, range.end, counts);
    }
    done_machines += counts.machines() - m0;
    done_halting += counts.halting_machines() - h0;
    ++done_units;
  };

  absl::Time last_report = start;
  auto report = [&](absl::Time now) {
    if (!options.progress) return;
    BuildProgress p;
    p.machines = done_machines.load();
    p.halting = done_halting.load();
    const double resumed = static_cast<double>(resumed_end - range.begin);
    p.fraction = total_work > 0
                     ? (resumed + p.machines - machines_before) / total_work
                     : 1;
    p.elapsed_s = absl::ToDoubleSeconds(now - start);
    p.machines_per_s =
        p.elapsed_s > 0 ? (p.machines - machines_before) / p.elapsed_s : 0;
    p.eta_s = p.machines_per_s > 0
                  ? total_work * (1 - p.fraction) / p.machines_per_s
                  : 0;
    p.units_done = first_unit + done_units.load();
    p.units_total = end_unit;
    options.progress(p);
  };
  auto poll = [&] {
    const absl::Time now = absl::Now();
    if ((options.cancel != nullptr && options.cancel->load()) ||
        now - start >= options.time_budget) {
      stop = true;
    }
    if (now - last_report >= options.progress_interval) {
      report(now);
      last_report = now;
    }
  };
  const absl::Duration poll_interval =
      std::min(absl::Milliseconds(50), options.progress_interval);

  auto provenance_of = [&](const OutputCounts& counts, uint64_t end) {
    CtmProvenance p;
    p.method = options.exhaustive ? "exhaustive" : "sampled";
    p.states = options.states;
    p.symbols = options.symbols;
    p.samples = counts.machines();
    p.halting = counts.halting_machines();
    p.step_limit = step_limit;
    if (!options.exhaustive) {
      p.seed = options.seed;
      p.mirrored = options.mirror;
      if (end > range.begin)
        p.sample_ranges.push_back({range.seed, range.begin, end});
      p.source = SampledSource(p, options.max_length);
    } else {
      p.source = BuildCommand(options);
    }
    return p;
  };
  auto fold = [&] {
    for (OutputCounts& c : partial) {
      total.Merge(c);
      c.Clear();
    }
  };

  // Sampled runs go in segments of chunks so that a checkpoint always sees a
  // prefix of the range: a segment is a few seconds of work, then its counts
  // are folded in.
  uint64_t next_unit = first_unit;
  absl::Time last_checkpoint = start;
  uint64_t segment = options.exhaustive ? end_unit : 4 * uint64_t(threads);
  absl::Status checkpoint_status;
  while (next_unit < end_unit && !stop.load()) {
    const uint64_t segment_end = std::min(end_unit, next_unit + segment);
    const absl::Time segment_start = absl::Now();
    next_unit = ParallelForPolling(threads, next_unit, segment_end, stop, body,
                                   poll, poll_interval);
    fold();
    const absl::Time now = absl::Now();
    // Aim at segments of about 5 s (or the checkpoint interval if shorter).
    const double took = absl::ToDoubleSeconds(now - segment_start);
    const double target =
        std::min(5.0, absl::ToDoubleSeconds(options.checkpoint_interval));
    if (took > 0) {
      segment =
          std::clamp<uint64_t>(static_cast<uint64_t>(segment * target / took),
                               threads, uint64_t{1} << 20);
    }
    if (options.checkpoint && next_unit < end_unit && !stop.load() &&
        now - last_checkpoint >= options.checkpoint_interval) {
      const uint64_t end = std::min(range.end, next_unit * Sampler::kChunkSize);
      checkpoint_status =
          options.checkpoint(ToCtmCounts(total, provenance_of(total, end)));
      if (!checkpoint_status.ok()) break;
      last_checkpoint = absl::Now();
    }
  }
  if (!checkpoint_status.ok()) return checkpoint_status;
  const absl::Time end_time = absl::Now();
  report(end_time);

  BuildResult result{std::move(total), false, 0, 0, 0, {}};
  result.complete = next_unit >= end_unit;
  result.steps = root_steps;
  for (int t = 0; t < threads; ++t) {
    result.steps +=
        options.exhaustive ? enumerators[t]->steps() : samplers[t]->steps();
  }
  result.seconds = absl::ToDoubleSeconds(end_time - start);
  result.threads = threads;
  const uint64_t done_end =
      options.exhaustive ? 0
                         : std::min(range.end, next_unit * Sampler::kChunkSize);
  result.provenance = provenance_of(result.counts, done_end);
  if (options.exhaustive && !result.complete) {
    absl::StrAppendFormat(&result.provenance.source,
                          "; PARTIAL: stopped after %d of %d subtrees",
                          next_unit, end_unit);
  }
  return result;
}

}  // namespace kplan::ctm
