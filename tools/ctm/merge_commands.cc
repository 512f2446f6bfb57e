// kplan-ctm merge / upgrade: work on counts files.
#include <cstdio>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table_io.h"
#include "core/ctm/merge_counts.h"
#include "tools/ctm/commands.h"

namespace kplan::ctm_tool {
namespace {

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "%s\n", s.ToString().c_str());
  return 1;
}

void PrintCounts(const std::string& path, const CtmCounts& c) {
  const CtmProvenance& p = c.provenance;
  std::printf("%s: (%d,%d), %llu machines, %llu halting, step limit %llu\n",
              path.c_str(), p.states, p.symbols,
              static_cast<unsigned long long>(p.samples),
              static_cast<unsigned long long>(p.halting),
              static_cast<unsigned long long>(p.step_limit));
  for (const CtmSampleRange& r : p.sample_ranges) {
    std::printf("  seed %llu: machines [%llu, %llu)\n",
                static_cast<unsigned long long>(r.seed),
                static_cast<unsigned long long>(r.begin),
                static_cast<unsigned long long>(r.end));
  }
}

}  // namespace

int RunMerge(const std::vector<std::string>& args) {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (args.empty() || out.empty()) {
    std::fprintf(stderr, "usage: kplan-ctm merge A B ... --out C\n");
    return 2;
  }
  std::vector<ctm::CountsPart> parts;
  for (const std::string& path : args) {
    absl::StatusOr<CtmCounts> c = LoadCtmCounts(path);
    if (!c.ok()) return Fail(c.status());
    parts.push_back({path, *std::move(c)});
  }
  absl::StatusOr<CtmCounts> merged = ctm::MergeCtmCounts(std::move(parts));
  if (!merged.ok()) return Fail(merged.status());
  if (absl::Status s = WriteCtmCounts(*merged, out); !s.ok()) return Fail(s);
  PrintCounts(out, *merged);
  return 0;
}

int RunUpgrade(const std::vector<std::string>& args) {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (args.size() != 1 || out.empty()) {
    std::fprintf(stderr, "usage: kplan-ctm upgrade OLD.kctm --out NEW.kctm\n");
    return 2;
  }
  absl::StatusOr<CtmTable> table = LoadCtmTable(args[0]);
  if (!table.ok()) return Fail(table.status());
  absl::StatusOr<CtmCounts> counts = ctm::RecoverCounts(*table);
  if (!counts.ok()) return Fail(counts.status());
  if (absl::Status s = WriteCtmCounts(*counts, out); !s.ok()) return Fail(s);
  PrintCounts(out, *counts);
  return 0;
}

}  // namespace kplan::ctm_tool
