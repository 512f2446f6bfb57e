#include "core/planning/objective_bounds.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace kplan {

double MaxComplexityBits(const CtmTable& table, const BdmConfig& config,
                         int64_t length) {
  if (length <= 0) return 0;
  double largest = 0;
  const int top = std::min(config.block, table.max_length());
  for (int n = 1; n <= top; ++n) {
    largest = std::max(largest, table.MissingValue(n));
  }
  const double count = static_cast<double>(length);
  return count * (largest + std::log2(count) + 1);
}

absl::Status CheckBeta(double beta, double max_bits, double reward_bound,
                       std::string_view field) {
  if (!(std::isfinite(beta) && beta >= 0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must be finite and >= 0, got %g", field, beta));
  }
  const double room = kMaxObjective - 2 * reward_bound;
  const double largest = max_bits > 0 ? room / max_bits : room;
  if (beta > largest) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s = %g times the largest complexity (%g bits) overflows the "
        "objective R - beta K; %s must be <= %g here",
        field, beta, max_bits, field, largest));
  }
  return absl::OkStatus();
}

}  // namespace kplan
