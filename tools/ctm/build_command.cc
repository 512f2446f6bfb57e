// kplan-ctm build: runs BuildCtm with a progress line and Ctrl-C handling,
// and writes the table.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "core/complexity/ctm_table_io.h"
#include "core/ctm/counts_to_table.h"
#include "core/ctm/ctm_builder.h"
#include "tools/ctm/commands.h"

namespace kplan::ctm_tool {
namespace {

std::atomic<bool> g_cancel{false};

// First Ctrl-C (or SIGTERM): finish the running units and write a partial
// table; a second one kills the process.
void OnInterrupt(int sig) {
  g_cancel.store(true);
  std::signal(sig, SIG_DFL);
}

std::string Duration(double s) {
  if (s < 60) return absl::StrFormat("%.1fs", s);
  if (s < 3600) return absl::StrFormat("%dm%02ds", int(s) / 60, int(s) % 60);
  return absl::StrFormat("%dh%02dm", int(s) / 3600, (int(s) / 60) % 60);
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
  if (o.exhaustive && o.samples != 0) {
    std::fprintf(stderr, "give either --exhaustive or --samples, not both\n");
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
  o.progress = [tty](const ctm::BuildProgress& p) {
    std::fprintf(stderr,
                 "%s[%6.2f%%] %.4g machines, %.4g halting, %.3g machines/s, "
                 "units %llu/%llu, elapsed %s, ETA %s   %s",
                 tty ? "\r" : "", 100 * p.fraction,
                 static_cast<double>(p.machines),
                 static_cast<double>(p.halting), p.machines_per_s,
                 static_cast<unsigned long long>(p.units_done),
                 static_cast<unsigned long long>(p.units_total),
                 Duration(p.elapsed_s).c_str(), Duration(p.eta_s).c_str(),
                 tty ? "" : "\n");
  };
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  absl::StatusOr<ctm::BuildResult> r = ctm::BuildCtm(o);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (tty) std::fprintf(stderr, "\n");
  if (!r.ok()) {
    std::fprintf(stderr, "build failed: %s\n", r.status().ToString().c_str());
    return 1;
  }
  CtmProvenance provenance = r->provenance;
  absl::StrAppendFormat(&provenance.source, "; %.0f s on %d threads",
                        r->seconds, r->threads);
  absl::StatusOr<CtmTable> table = ctm::CountsToTable(
      r->counts, CtmTableNameFromPath(out), std::move(provenance));
  if (!table.ok()) {
    std::fprintf(stderr, "%s\n", table.status().ToString().c_str());
    return 1;
  }
  if (absl::Status s = WriteCtmTable(*table, out); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.ToString().c_str());
    return 1;
  }
  std::printf(
      "%s: %s (%d,%d), %llu machines, %llu halting, step limit %llu%s\n"
      "  %.2f s on %d threads: %.4g steps/s, %.4g machines/s\n"
      "  lengths 1..%d, %llu classes present\n",
      out.c_str(), table->provenance().method.c_str(), o.states, o.symbols,
      static_cast<unsigned long long>(r->counts.machines()),
      static_cast<unsigned long long>(r->counts.halting_machines()),
      static_cast<unsigned long long>(table->provenance().step_limit),
      r->complete ? "" : " (PARTIAL)", r->seconds, r->threads,
      r->steps / r->seconds, r->counts.machines() / r->seconds,
      table->max_length(), static_cast<unsigned long long>(table->rows()));
  return 0;
}

}  // namespace kplan::ctm_tool
