#include "core/ctm/merge_counts.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/ctm/ctm_builder.h"

namespace kplan::ctm {
namespace {

std::string Space(const CtmCounts& c) {
  const CtmProvenance& p = c.provenance;
  return absl::StrFormat(
      "(%d,%d) machines, step limit %d, lengths 1..%d, alphabet %d, %s",
      p.states, p.symbols, p.step_limit, c.max_length(), c.alphabet(),
      p.mirrored ? "mirrored" : "not mirrored");
}

struct NamedRange {
  CtmSampleRange range;
  const std::string* name;
};

}  // namespace

absl::StatusOr<CtmCounts> MergeCtmCounts(std::vector<CountsPart> parts) {
  if (parts.empty()) return absl::InvalidArgumentError("nothing to merge");
  std::vector<NamedRange> ranges;
  for (const CountsPart& part : parts) {
    const CtmProvenance& p = part.counts.provenance;
    if (p.method != "sampled") {
      return absl::FailedPreconditionError(absl::StrFormat(
          "%s is %s, not sampled: only counts of disjoint samples add up (an "
          "exhaustive table already counts every machine once)",
          part.name, p.method.empty() ? "of unknown method" : p.method));
    }
    if (Space(part.counts) != Space(parts[0].counts)) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "%s is from %s but %s is from %s: only the same machine space, step "
          "limit, lengths and mirroring merge",
          parts[0].name, Space(parts[0].counts), part.name,
          Space(part.counts)));
    }
    if (p.sample_ranges.empty()) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "%s records no sample ranges, so it cannot be shown disjoint from "
          "the others",
          part.name));
    }
    for (const CtmSampleRange& r : p.sample_ranges) {
      ranges.push_back({r, &part.name});
    }
  }
  std::sort(ranges.begin(), ranges.end(),
            [](const NamedRange& a, const NamedRange& b) {
              return std::tie(a.range.seed, a.range.begin) <
                     std::tie(b.range.seed, b.range.begin);
            });
  std::vector<CtmSampleRange> joined;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const CtmSampleRange& r = ranges[i].range;
    if (i > 0 && ranges[i - 1].range.seed == r.seed &&
        ranges[i - 1].range.end > r.begin) {
      const CtmSampleRange& q = ranges[i - 1].range;
      return absl::FailedPreconditionError(absl::StrFormat(
          "%s and %s both hold machines [%d, %d) of seed %d: merging would "
          "count them twice",
          *ranges[i - 1].name, *ranges[i].name, std::max(q.begin, r.begin),
          std::min(q.end, r.end), r.seed));
    }
    if (!joined.empty() && joined.back().seed == r.seed &&
        joined.back().end == r.begin) {
      joined.back().end = r.end;
    } else {
      joined.push_back(r);
    }
  }

  CtmCounts merged = std::move(parts[0].counts);
  CtmProvenance& p = merged.provenance;
  for (size_t k = 1; k < parts.size(); ++k) {
    const CtmCounts& c = parts[k].counts;
    bool overflow =
        __builtin_add_overflow(merged.halting_weight, c.halting_weight,
                               &merged.halting_weight) ||
        __builtin_add_overflow(merged.too_long_weight, c.too_long_weight,
                               &merged.too_long_weight) ||
        __builtin_add_overflow(p.samples, c.provenance.samples, &p.samples) ||
        __builtin_add_overflow(p.halting, c.provenance.halting, &p.halting);
    for (int n = 0; n < merged.max_length() && !overflow; ++n) {
      std::vector<uint64_t>& mine = merged.counts[n];
      const std::vector<uint64_t>& theirs = c.counts[n];
      for (size_t i = 0; i < mine.size(); ++i) {
        overflow |= __builtin_add_overflow(mine[i], theirs[i], &mine[i]);
      }
    }
    if (overflow) {
      return absl::FailedPreconditionError(
          absl::StrFormat("merging %s overflows 64-bit counts", parts[k].name));
    }
  }
  p.sample_ranges = std::move(joined);
  p.seed = p.sample_ranges[0].seed;
  p.source = SampledSource(p, merged.max_length());
  return merged;
}

absl::StatusOr<CtmCounts> RecoverCounts(const CtmTable& table) {
  const CtmProvenance& p = table.provenance();
  auto refuse = [&](absl::string_view why) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot recover counts of ", table.name(), ": ", why));
  };
  if (p.method != "sampled") return refuse("it is not a sampled table");
  if (p.samples == 0 || p.halting == 0 || p.step_limit == 0 || p.states == 0 ||
      p.symbols != table.alphabet()) {
    return refuse("its provenance does not record the machines behind it");
  }
  if (!p.sample_ranges.empty()) return refuse("it already has counts");
  // A version-1 sampled build stopped early ("PARTIAL") had finished a
  // prefix of its chunks and recorded exactly those machines, so it is
  // machines [0, samples) like a complete one.
  const bool mirrored = !absl::StrContains(p.source, "--nomirror");
  CtmCounts c;
  c.index = std::make_shared<const NormalizedIndex>(table.index());
  c.halting_weight = mirrored ? 2 * p.halting : p.halting;
  c.provenance = p;
  c.provenance.mirrored = mirrored;
  c.provenance.sample_ranges = {{p.seed, 0, p.samples}};
  const double log_halting = std::log2(static_cast<double>(c.halting_weight));
  uint64_t recorded = 0;
  Symbol s[NormalizedIndex::kMaxLength];
  c.counts.resize(table.max_length());
  for (int n = 1; n <= table.max_length(); ++n) {
    std::vector<uint64_t>& row = c.counts[n - 1];
    row.assign(table.index().Size(n), 0);
    for (uint32_t i = 0; i < row.size(); ++i) {
      if (!table.Present(n, i)) continue;
      table.index().StringAt(n, i, s);
      int distinct = 0;
      for (int j = 0; j < n; ++j) distinct = std::max<int>(distinct, s[j] + 1);
      const double log_size = std::log2(
          static_cast<double>(CtmClassSize(table.alphabet(), distinct)));
      const double count =
          std::round(std::exp2(log_halting + log_size - table.ValueAt(n, i)));
      if (!(count >= 1) || count > static_cast<double>(c.halting_weight)) {
        return refuse(
            absl::StrFormat("length %d class %d gives count %g", n, i, count));
      }
      row[i] = static_cast<uint64_t>(count);
      recorded += row[i];
    }
  }
  if (recorded > c.halting_weight) {
    return refuse("its values add up to more than its halting machines");
  }
  c.too_long_weight = c.halting_weight - recorded;
  c.provenance.source = SampledSource(c.provenance, c.max_length());
  // Accept only an exact round trip.
  absl::StatusOr<CtmTable> again = CtmTable::FromCounts(table.name(), c);
  if (!again.ok()) return again.status();
  if (again->max_length() != table.max_length()) {
    return refuse("the recovered counts give other lengths");
  }
  for (int n = 1; n <= table.max_length(); ++n) {
    for (uint32_t i = 0; i < table.index().Size(n); ++i) {
      const double a = again->ValueAt(n, i), b = table.ValueAt(n, i);
      if (again->Present(n, i) != table.Present(n, i) ||
          std::memcmp(&a, &b, sizeof(a)) != 0) {
        return refuse(absl::StrFormat(
            "length %d class %d does not round-trip (%.17g vs %.17g)", n, i, a,
            b));
      }
    }
  }
  return c;
}

}  // namespace kplan::ctm
