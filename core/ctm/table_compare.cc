#include "core/ctm/table_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/ctm/random.h"

namespace kplan::ctm {
namespace {

std::vector<double> Ranks(absl::Span<const double> v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double average = 0.5 * static_cast<double>(i + j) + 1;
    for (size_t k = i; k <= j; ++k) rank[order[k]] = average;
    i = j + 1;
  }
  return rank;
}

// Fills s (its size given) with a sequence of `kind` over m symbols.
void RandomSequence(SequenceKind kind, uint32_t m, Rng& rng,
                    std::vector<Symbol>& s) {
  const uint32_t family = kind == SequenceKind::kUniform ? 0 : rng.Below(3);
  if (family == 0) {
    // Uniform over the first k symbols of a random relabeling (k = m for
    // kUniform).
    const uint32_t k = kind == SequenceKind::kUniform ? m : 1 + rng.Below(m);
    const Symbol offset = static_cast<Symbol>(rng.Below(m));
    for (Symbol& c : s) c = static_cast<Symbol>((offset + rng.Below(k)) % m);
  } else if (family == 1) {
    Symbol pattern[12];
    const uint32_t period = 1 + rng.Below(12);
    for (uint32_t i = 0; i < period; ++i) {
      pattern[i] = static_cast<Symbol>(rng.Below(m));
    }
    for (size_t i = 0; i < s.size(); ++i) s[i] = pattern[i % period];
  } else {
    // A run continues with probability 1 - 1/mean.
    const uint32_t mean = 1 + rng.Below(8);
    Symbol c = static_cast<Symbol>(rng.Below(m));
    for (Symbol& x : s) {
      x = c;
      if (rng.Below(mean) == 0) c = static_cast<Symbol>(rng.Below(m));
    }
  }
}

}  // namespace

double SpearmanCorrelation(absl::Span<const double> x,
                           absl::Span<const double> y) {
  const size_t n = x.size();
  if (n < 2 || y.size() != n) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rx = Ranks(x), ry = Ranks(y);
  const double mean = 0.5 * static_cast<double>(n + 1);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = rx[i] - mean, dy = ry[i] - mean;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

absl::StatusOr<TableComparison> CompareTables(const CtmTable& a,
                                              const CtmTable& b) {
  if (a.alphabet() != b.alphabet()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("tables %s and %s have alphabets %d and %d", a.name(),
                        b.name(), a.alphabet(), b.alphabet()));
  }
  TableComparison result;
  std::vector<double> all_a, all_b;
  const int max_length = std::min(a.max_length(), b.max_length());
  for (int n = 1; n <= max_length; ++n) {
    LengthComparison c;
    c.length = n;
    c.classes = a.index().Size(n);
    std::vector<double> va, vb;
    double abs_sum = 0;
    for (uint32_t i = 0; i < c.classes; ++i) {
      const bool pa = a.Present(n, i), pb = b.Present(n, i);
      c.present_a += pa;
      c.present_b += pb;
      if (!pa || !pb) continue;
      va.push_back(a.ValueAt(n, i));
      vb.push_back(b.ValueAt(n, i));
      abs_sum += std::abs(va.back() - vb.back());
    }
    c.shared = va.size();
    c.spearman = SpearmanCorrelation(va, vb);
    c.mean_abs_diff = c.shared > 0 ? abs_sum / c.shared : 0;
    result.overall.classes += c.classes;
    result.overall.present_a += c.present_a;
    result.overall.present_b += c.present_b;
    result.overall.shared += c.shared;
    result.overall.mean_abs_diff += abs_sum;
    all_a.insert(all_a.end(), va.begin(), va.end());
    all_b.insert(all_b.end(), vb.begin(), vb.end());
    result.lengths.push_back(c);
  }
  result.overall.spearman = SpearmanCorrelation(all_a, all_b);
  if (result.overall.shared > 0) {
    result.overall.mean_abs_diff /= result.overall.shared;
  }
  return result;
}

std::string FormatComparison(const TableComparison& c) {
  std::string out =
      "length   classes  coverage_a  coverage_b    shared  spearman  "
      "mean_abs_diff\n";
  auto line = [&](const LengthComparison& l) {
    absl::StrAppendFormat(
        &out, "%6s %9d %10.4f%% %10.4f%% %9d %9.5f %14.5f\n",
        l.length == 0 ? std::string("all") : absl::StrCat(l.length), l.classes,
        100.0 * l.present_a / l.classes, 100.0 * l.present_b / l.classes,
        l.shared, l.spearman, l.mean_abs_diff);
  };
  for (const LengthComparison& l : c.lengths) line(l);
  line(c.overall);
  return out;
}

absl::StatusOr<BdmAgreement> CompareBdm(std::shared_ptr<const CtmTable> a,
                                        std::shared_ptr<const CtmTable> b,
                                        const BdmConfig& config,
                                        SequenceKind kind, int sequences,
                                        int max_length, uint64_t seed) {
  if (a->alphabet() != b->alphabet()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("tables %s and %s have alphabets %d and %d", a->name(),
                        b->name(), a->alphabet(), b->alphabet()));
  }
  if (sequences < 1 || max_length < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "need sequences >= 1 and max_length >= 1, got %d and %d", sequences,
        max_length));
  }
  absl::StatusOr<BdmEstimator> ea = BdmEstimator::Create(a, config);
  if (!ea.ok()) return ea.status();
  absl::StatusOr<BdmEstimator> eb = BdmEstimator::Create(b, config);
  if (!eb.ok()) return eb.status();
  BdmAgreement result;
  result.kind = kind;
  result.sequences = sequences;
  result.max_length = max_length;
  result.seed = seed;
  result.config = config;
  Rng rng(seed, 0);
  std::vector<Symbol> s;
  const uint32_t m = static_cast<uint32_t>(a->alphabet());
  for (int k = 0; k < sequences; ++k) {
    s.resize(1 + rng.Below(static_cast<uint32_t>(max_length)));
    RandomSequence(kind, m, rng, s);
    const double x = ea->EstimateUnchecked(s), y = eb->EstimateUnchecked(s);
    result.mean_a += x;
    result.mean_b += y;
    result.mean_abs_diff += std::abs(x - y);
    result.max_abs_diff = std::max(result.max_abs_diff, std::abs(x - y));
  }
  result.mean_a /= sequences;
  result.mean_b /= sequences;
  result.mean_abs_diff /= sequences;
  return result;
}

std::string FormatBdmAgreement(const BdmAgreement& a) {
  return absl::StrFormat(
      "BDM (%s, block %d, min length %d) of %d %s random sequences of length "
      "1..%d (seed %d): mean |A - B| %.3f bits, max %.3f bits (mean A %.2f, "
      "mean B %.2f)\n",
      PartitionName(a.config.partition), a.config.block, a.config.min_length,
      a.sequences, a.kind == SequenceKind::kUniform ? "uniform" : "structured",
      a.max_length, a.seed, a.mean_abs_diff, a.max_abs_diff, a.mean_a,
      a.mean_b);
}

}  // namespace kplan::ctm
