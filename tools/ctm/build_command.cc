// kplan-ctm build: runs BuildCtm with a progress line, Ctrl-C / SIGTERM
// handling and checkpoints, and writes the table.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table_io.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/ctm_builder.h"
#include "tools/ctm/commands.h"

namespace kplan::ctm_tool {
namespace {

std::atomic<bool> g_cancel{false};

// First Ctrl-C (or SIGTERM): finish the running units and write the
// checkpoint (or a partial table); a second one kills the process.
void OnInterrupt(int sig) {
  g_cancel.store(true);
  std::signal(sig, SIG_DFL);
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "%s\n", s.ToString().c_str());
  return 1;
}

std::string Duration(double s) {
  if (s < 60) return absl::StrFormat("%.1fs", s);
  if (s < 3600) return absl::StrFormat("%dm%02ds", int(s) / 60, int(s) % 60);
  return absl::StrFormat("%dh%02dm", int(s) / 3600, (int(s) / 60) % 60);
}

// "I/N" -> (I, N); false if malformed.
bool ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  return slash != std::string::npos &&
         absl::SimpleAtoi(text.substr(0, slash), index) &&
         absl::SimpleAtoi(text.substr(slash + 1), count);
}

void PrintProgress(bool tty, const ctm::BuildProgress& p) {
  std::fprintf(stderr,
               "%s[%6.2f%%] %.4g machines, %.4g halting, %.3g machines/s, "
               "units %llu/%llu, elapsed %s, ETA %s   %s",
               tty ? "\r" : "", 100 * p.fraction,
               static_cast<double>(p.machines), static_cast<double>(p.halting),
               p.machines_per_s, static_cast<unsigned long long>(p.units_done),
               static_cast<unsigned long long>(p.units_total),
               Duration(p.elapsed_s).c_str(), Duration(p.eta_s).c_str(),
               tty ? "" : "\n");
}

// The table file a build writes: counts (.kctm) or values (.tsv).
absl::Status WriteBuild(const CtmCounts& counts, const std::string& path) {
  if (!absl::EndsWith(path, ".tsv")) return WriteCtmCounts(counts, path);
  absl::StatusOr<CtmTable> table =
      CtmTable::FromCounts(CtmTableNameFromPath(path), counts);
  if (!table.ok()) return table.status();
  return WriteCtmTable(*table, path);
}

}  // namespace

int RunBuild(const std::vector<std::string>& args) {
  if (!args.empty()) {
    std::fprintf(stderr, "build takes no positional arguments\n");
    return 2;
  }
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) {
    std::fprintf(stderr, "build needs --out FILE\n");
    return 2;
  }
  ctm::BuildOptions o;
  o.states = absl::GetFlag(FLAGS_states);
  o.symbols = absl::GetFlag(FLAGS_symbols);
  o.exhaustive = absl::GetFlag(FLAGS_exhaustive);
  o.samples = absl::GetFlag(FLAGS_samples);
  o.first_sample = absl::GetFlag(FLAGS_first_sample);
  if (o.exhaustive && o.samples != 0) {
    std::fprintf(stderr, "give either --exhaustive or --samples, not both\n");
    return 2;
  }
  if (const std::string shard = absl::GetFlag(FLAGS_shard);
      !shard.empty() && !ParseShard(shard, &o.shard_index, &o.shard_count)) {
    std::fprintf(stderr, "--shard must be I/N (e.g. 3/8), got \"%s\"\n",
                 shard.c_str());
    return 2;
  }
  o.step_limit = absl::GetFlag(FLAGS_max_steps);
  o.max_length = absl::GetFlag(FLAGS_max_length);
  o.seed = absl::GetFlag(FLAGS_seed);
  o.threads = absl::GetFlag(FLAGS_threads);
  o.time_budget = absl::GetFlag(FLAGS_time_budget);
  o.mirror = absl::GetFlag(FLAGS_mirror);
  o.relabel = absl::GetFlag(FLAGS_relabel);
  o.filters = absl::GetFlag(FLAGS_filters);
  o.cancel = &g_cancel;
  const bool tty = isatty(STDERR_FILENO);
  o.progress_interval = tty ? absl::Seconds(1) : absl::Seconds(30);
  o.progress = [tty](const ctm::BuildProgress& p) { PrintProgress(tty, p); };

  // A rejected option is a usage error (2), so that a batch system does not
  // retry it: checked here, before any work, the same way BuildCtm does.
  if (!o.exhaustive) {
    absl::StatusOr<CtmSampleRange> range = ctm::SampleRangeOf(o);
    if (!range.ok()) {
      std::fprintf(stderr, "%s\n", range.status().ToString().c_str());
      return 2;
    }
    // An --out that already holds exactly this build (a rerun after the
    // checkpoint was folded into it) is done.
    if (absl::EndsWith(out, kCtmBinaryExtension) &&
        std::filesystem::exists(out)) {
      absl::StatusOr<CtmCounts> done = LoadCtmCounts(out);
      if (done.ok() && ctm::CheckResume(*done, o).ok() &&
          done->provenance.sample_ranges[0].end == range->end) {
        std::printf("%s already holds this build (machines [%llu, %llu))\n",
                    out.c_str(), static_cast<unsigned long long>(range->begin),
                    static_cast<unsigned long long>(range->end));
        return 0;
      }
    }
  }

  const std::string checkpoint = absl::GetFlag(FLAGS_checkpoint);
  std::optional<CtmCounts> resume;
  if (!checkpoint.empty()) {
    if (o.exhaustive) {
      std::fprintf(stderr, "an exhaustive build takes no --checkpoint\n");
      return 2;
    }
    if (std::filesystem::exists(checkpoint)) {
      absl::StatusOr<CtmCounts> c = LoadCtmCounts(checkpoint);
      if (!c.ok()) return Fail(c.status());
      if (absl::Status s = ctm::CheckResume(*c, o); !s.ok()) {
        // Another build's checkpoint: retrying cannot help.
        std::fprintf(stderr, "%s: %s\n", checkpoint.c_str(),
                     s.ToString().c_str());
        return 2;
      }
      const CtmSampleRange& done = c->provenance.sample_ranges[0];
      std::fprintf(stderr, "continuing from %s: machines [%llu, %llu) done\n",
                   checkpoint.c_str(),
                   static_cast<unsigned long long>(done.begin),
                   static_cast<unsigned long long>(done.end));
      resume = *std::move(c);
      o.resume = &*resume;
    }
    o.checkpoint_interval = absl::GetFlag(FLAGS_checkpoint_interval);
    o.checkpoint = [&checkpoint](const CtmCounts& c) {
      return WriteCtmCounts(c, checkpoint);
    };
  }

  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  absl::StatusOr<ctm::BuildResult> r = ctm::BuildCtm(o);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (tty) std::fprintf(stderr, "\n");
  if (!r.ok()) {
    std::fprintf(stderr, "build failed: %s\n", r.status().ToString().c_str());
    return r.status().code() == absl::StatusCode::kInvalidArgument ? 2 : 1;
  }
  const CtmCounts counts = ctm::ToCtmCounts(r->counts, r->provenance);
  const uint64_t ran = r->counts.machines() -
                       (resume.has_value() ? resume->provenance.samples : 0);
  if (!r->complete && !checkpoint.empty()) {
    if (r->counts.machines() > 0) {
      if (absl::Status s = WriteCtmCounts(counts, checkpoint); !s.ok()) {
        return Fail(s);
      }
    }
    std::printf(
        "stopped after %llu machines (%llu of this range in all); counts in "
        "%s: run the same command again to continue\n",
        static_cast<unsigned long long>(ran),
        static_cast<unsigned long long>(r->counts.machines()),
        checkpoint.c_str());
    return kExitStopped;
  }
  if (absl::Status s = WriteBuild(counts, out); !s.ok()) return Fail(s);
  if (!checkpoint.empty() && checkpoint != out) {
    std::filesystem::remove(checkpoint);
  }
  absl::StatusOr<CtmTable> table = CtmTable::FromCounts(out, counts);
  std::printf(
      "%s: %s (%d,%d), %llu machines, %llu halting, step limit %llu%s\n"
      "  %.2f s on %d threads: %.4g steps/s, %.4g machines/s\n"
      "  lengths 1..%d, %llu classes present\n",
      out.c_str(), r->provenance.method.c_str(), o.states, o.symbols,
      static_cast<unsigned long long>(r->counts.machines()),
      static_cast<unsigned long long>(r->counts.halting_machines()),
      static_cast<unsigned long long>(r->provenance.step_limit),
      r->complete ? "" : " (PARTIAL)", r->seconds, r->threads,
      r->steps / r->seconds, ran / r->seconds,
      table.ok() ? table->max_length() : 0,
      static_cast<unsigned long long>(table.ok() ? table->rows() : 0));
  return r->complete ? 0 : kExitStopped;
}

}  // namespace kplan::ctm_tool
