// kplan-ctm compare / info / convert: work on table files.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/match.h"
#include "absl/strings/str_format.h"
#include "core/complexity/ctm_table_io.h"
#include "core/complexity/symbols.h"
#include "core/ctm/table_compare.h"
#include "tools/ctm/commands.h"

namespace kplan::ctm_tool {
namespace {

absl::StatusOr<CtmTable> Load(const std::string& path) {
  return LoadCtmTable(path, absl::GetFlag(FLAGS_alphabet));
}

int Fail(const absl::Status& s) {
  std::fprintf(stderr, "%s\n", s.ToString().c_str());
  return 1;
}

}  // namespace

int RunCompare(const std::vector<std::string>& args) {
  if (args.size() != 2) {
    std::fprintf(stderr, "usage: kplan-ctm compare A B\n");
    return 2;
  }
  absl::StatusOr<CtmTable> a = Load(args[0]);
  if (!a.ok()) return Fail(a.status());
  absl::StatusOr<CtmTable> b = Load(args[1]);
  if (!b.ok()) return Fail(b.status());
  absl::StatusOr<ctm::TableComparison> c = ctm::CompareTables(*a, *b);
  if (!c.ok()) return Fail(c.status());
  std::printf("A = %s\nB = %s\n%s", args[0].c_str(), args[1].c_str(),
              ctm::FormatComparison(*c).c_str());
  // BDM with the service's default decomposition where both tables have
  // its block length, else with the longest block both have.
  BdmConfig config;
  config.block = std::min({config.block, a->max_length(), b->max_length()});
  config.min_length = std::min(config.min_length, config.block);
  auto ta = std::make_shared<const CtmTable>(*std::move(a));
  auto tb = std::make_shared<const CtmTable>(*std::move(b));
  for (ctm::SequenceKind kind :
       {ctm::SequenceKind::kStructured, ctm::SequenceKind::kUniform}) {
    absl::StatusOr<ctm::BdmAgreement> bdm = ctm::CompareBdm(
        ta, tb, config, kind, absl::GetFlag(FLAGS_bdm_sequences),
        absl::GetFlag(FLAGS_bdm_length), absl::GetFlag(FLAGS_bdm_seed));
    if (!bdm.ok()) return Fail(bdm.status());
    std::printf("%s", ctm::FormatBdmAgreement(*bdm).c_str());
  }
  return 0;
}

int RunInfo(const std::vector<std::string>& args) {
  if (args.size() != 1) {
    std::fprintf(stderr, "usage: kplan-ctm info FILE\n");
    return 2;
  }
  absl::StatusOr<CtmTable> t = Load(args[0]);
  if (!t.ok()) return Fail(t.status());
  const CtmProvenance& p = t->provenance();
  std::printf(
      "table     %s\nalphabet  %d\nlengths   1..%d\nrows      %llu\n"
      "method    %s\nmachines  (%d,%d), %llu run, %llu halting, step limit "
      "%llu, seed %llu\nsource    %s\n",
      t->name().c_str(), t->alphabet(), t->max_length(),
      static_cast<unsigned long long>(t->rows()), p.method.c_str(), p.states,
      p.symbols, static_cast<unsigned long long>(p.samples),
      static_cast<unsigned long long>(p.halting),
      static_cast<unsigned long long>(p.step_limit),
      static_cast<unsigned long long>(p.seed), p.source.c_str());
  if (!p.sample_ranges.empty()) {
    std::printf("counts    kept (mergeable), outputs %s\n",
                p.mirrored ? "also recorded mirrored" : "recorded as run");
    for (const CtmSampleRange& r : p.sample_ranges) {
      std::printf("sample    seed %llu: machines [%llu, %llu)\n",
                  static_cast<unsigned long long>(r.seed),
                  static_cast<unsigned long long>(r.begin),
                  static_cast<unsigned long long>(r.end));
    }
  }
  std::printf(
      "length   classes   present  coverage   min_bits   max_bits  "
      "simplest\n");
  std::vector<Symbol> s(t->max_length());
  for (int n = 1; n <= t->max_length(); ++n) {
    const uint32_t size = t->index().Size(n);
    double max = 0;
    uint32_t best = 0;
    for (uint32_t i = 0; i < size; ++i) {
      if (!t->Present(n, i)) continue;
      max = std::max(max, t->ValueAt(n, i));
      if (!t->Present(n, best) || t->ValueAt(n, i) < t->ValueAt(n, best)) {
        best = i;
      }
    }
    t->index().StringAt(n, best, s.data());
    std::printf("%6d %9u %9llu %8.3f%% %10.4f %10.4f  %s\n", n, size,
                static_cast<unsigned long long>(t->rows(n)),
                100.0 * t->rows(n) / size, t->MinValue(n), max,
                FormatDigits(absl::MakeConstSpan(s.data(), n)).c_str());
  }
  return 0;
}

int RunConvert(const std::vector<std::string>& args) {
  if (args.size() != 2) {
    std::fprintf(stderr, "usage: kplan-ctm convert IN OUT(.kctm|.tsv)\n");
    return 2;
  }
  absl::StatusOr<CtmTable> t = Load(args[0]);
  if (!t.ok()) return Fail(t.status());
  // Binary to binary keeps a counts table's counts (a rename or copy);
  // TSV holds values only.
  absl::StatusOr<CtmCounts> counts = LoadCtmCounts(args[0]);
  const absl::Status written = counts.ok() && !absl::EndsWith(args[1], ".tsv")
                                   ? WriteCtmCounts(*counts, args[1])
                                   : WriteCtmTable(*t, args[1]);
  if (!written.ok()) return Fail(written);
  std::printf("%s -> %s: alphabet %d, lengths 1..%d, %llu rows\n",
              args[0].c_str(), args[1].c_str(), t->alphabet(), t->max_length(),
              static_cast<unsigned long long>(t->rows()));
  return 0;
}

}  // namespace kplan::ctm_tool
