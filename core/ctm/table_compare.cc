#include "core/ctm/table_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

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

}  // namespace kplan::ctm
