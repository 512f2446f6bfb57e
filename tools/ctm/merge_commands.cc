// kplan-ctm merge / upgrade: work on counts files.
#include <cstdio>
#include <optional>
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
  // One input at a time, so memory holds two tables whatever their number;
  // each step checks the next input against everything merged so far.
  std::optional<CtmCounts> merged;
  std::string merged_name;
  for (size_t k = 0; k < args.size(); ++k) {
    absl::StatusOr<CtmCounts> c = LoadCtmCounts(args[k]);
    if (!c.ok()) return Fail(c.status());
    std::vector<ctm::CountsPart> parts;
    if (merged.has_value()) {
      parts.push_back({merged_name, *std::move(merged)});
    }
    parts.push_back({args[k], *std::move(c)});
    absl::StatusOr<CtmCounts> next = ctm::MergeCtmCounts(std::move(parts));
    if (!next.ok()) return Fail(next.status());
    merged = *std::move(next);
    merged_name =
        k == 0 ? args[0]
               : absl::StrFormat("the merge of %s..%s", args[0], args[k]);
  }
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
