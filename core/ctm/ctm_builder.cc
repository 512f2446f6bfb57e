#include "core/ctm/ctm_builder.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/time/clock.h"
#include "core/ctm/machine.h"
#include "core/ctm/sampler.h"
#include "core/ctm/tree_enumerator.h"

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
    absl::StrAppendFormat(&cmd, " --samples %d --seed %d", o.samples, o.seed);
  }
  absl::StrAppendFormat(&cmd, " --max_steps %d --max_length %d", steps,
                        o.max_length);
  if (!o.mirror) absl::StrAppend(&cmd, " --nomirror");
  if (!o.relabel) absl::StrAppend(&cmd, " --norelabel");
  if (!o.filters) absl::StrAppend(&cmd, " --nofilters");
  return cmd;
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
  if (!options.exhaustive && options.samples == 0) {
    return absl::InvalidArgumentError(
        "a sampled run needs samples > 0 (or exhaustive)");
  }
  absl::StatusOr<OutputCounts> empty = OutputCounts::Create(
      options.symbols, options.max_length, options.track_strings);
  if (!empty.ok()) return empty.status();

  int threads = options.threads;
  if (threads <= 0) {
    threads =
        std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  }
  const absl::Time start = absl::Now();

  // Units of work, independent of the thread count.
  OutputCounts root = *empty;
  std::vector<TreeEnumerator::Task> tasks;
  uint64_t root_steps = 0;
  uint64_t units = 0;
  double total_work = 0;  // machines
  TreeEnumerator::Options tree_options{step_limit, options.mirror,
                                       options.relabel, options.filters};
  Sampler::Options sample_options{step_limit, options.seed, options.mirror,
                                  options.filters};
  if (options.exhaustive) {
    TreeEnumerator root_enumerator(*space, tree_options);
    root_enumerator.ExploreRoot(
        root, std::min(kFrontierDepth, space->entries() - 1), &tasks);
    root_steps = root_enumerator.steps();
    units = tasks.size();
    total_work = static_cast<double>(space->Power(space->entries()));
  } else {
    units = Sampler::Chunks(options.samples);
    total_work = static_cast<double>(options.samples);
  }

  std::atomic<uint64_t> next_unit{0};
  std::atomic<uint64_t> done_units{0};
  std::atomic<uint64_t> done_machines{root.machines()};
  std::atomic<uint64_t> done_halting{root.halting_machines()};
  std::atomic<int> running{threads};
  std::atomic<bool> stop{false};
  std::vector<OutputCounts> partial(threads, *empty);
  std::vector<uint64_t> steps(threads, 0);
  auto worker = [&](int t) {
    OutputCounts& counts = partial[t];
    std::unique_ptr<TreeEnumerator> enumerator;
    std::unique_ptr<Sampler> sampler;
    if (options.exhaustive) {
      enumerator = std::make_unique<TreeEnumerator>(*space, tree_options);
    } else {
      sampler = std::make_unique<Sampler>(*space, sample_options);
    }
    while (!stop.load(std::memory_order_relaxed)) {
      const uint64_t u = next_unit.fetch_add(1);
      if (u >= units) break;
      const uint64_t machines_before = counts.machines();
      const uint64_t halting_before = counts.halting_machines();
      if (enumerator != nullptr) {
        enumerator->ExploreTask(tasks[u], counts);
      } else {
        sampler->RunChunk(u, options.samples, counts);
      }
      done_machines += counts.machines() - machines_before;
      done_halting += counts.halting_machines() - halting_before;
      ++done_units;
    }
    steps[t] = enumerator != nullptr ? enumerator->steps() : sampler->steps();
    --running;
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker, t);

  absl::Time last_report = start;
  auto report = [&](absl::Time now) {
    if (!options.progress) return;
    BuildProgress p;
    p.machines = done_machines.load();
    p.halting = done_halting.load();
    p.fraction = total_work > 0 ? p.machines / total_work : 1;
    p.elapsed_s = absl::ToDoubleSeconds(now - start);
    p.machines_per_s = p.elapsed_s > 0 ? p.machines / p.elapsed_s : 0;
    p.eta_s = p.fraction > 0 ? p.elapsed_s * (1 - p.fraction) / p.fraction : 0;
    p.units_done = done_units.load();
    p.units_total = units;
    options.progress(p);
  };
  const absl::Duration poll =
      std::min(absl::Milliseconds(50), options.progress_interval);
  while (running.load() > 0) {
    absl::SleepFor(poll);
    const absl::Time now = absl::Now();
    if ((options.cancel != nullptr && options.cancel->load()) ||
        now - start >= options.time_budget) {
      stop = true;
    }
    if (now - last_report >= options.progress_interval) {
      report(now);
      last_report = now;
    }
  }
  for (std::thread& th : pool) th.join();
  const absl::Time end = absl::Now();
  report(end);

  BuildResult result{std::move(root), false, 0, 0, 0, {}};
  for (const OutputCounts& c : partial) result.counts.Merge(c);
  result.complete = done_units.load() == units;
  result.steps = root_steps;
  for (uint64_t s : steps) result.steps += s;
  result.seconds = absl::ToDoubleSeconds(end - start);
  result.threads = threads;

  CtmProvenance& p = result.provenance;
  p.method = options.exhaustive ? "exhaustive" : "sampled";
  p.states = options.states;
  p.symbols = options.symbols;
  p.samples = result.counts.machines();
  p.halting = result.counts.halting_machines();
  p.step_limit = step_limit;
  p.seed = options.exhaustive ? 0 : options.seed;
  // A stopped sampled run has run a prefix of the chunks (every chunk taken
  // is finished), so it equals a complete run with that many samples.
  BuildOptions reproduce = options;
  if (!options.exhaustive) reproduce.samples = result.counts.machines();
  p.source = BuildCommand(reproduce);
  if (!options.exhaustive && options.mirror) {
    absl::StrAppend(&p.source, "; outputs also recorded mirrored");
  }
  if (!result.complete) {
    absl::StrAppendFormat(&p.source, "; PARTIAL: stopped after %d of %d %s",
                          done_units.load(), units,
                          options.exhaustive ? "subtrees" : "chunks");
  }
  return result;
}

}  // namespace kplan::ctm
