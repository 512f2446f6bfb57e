#include "core/ctm/machine.h"

#include "absl/status/status.h"
#include "absl/strings/str_format.h"

namespace kplan::ctm {

absl::StatusOr<MachineSpace> MachineSpace::Create(int states, int symbols) {
  if (states < 1 || states > kMaxStates) {
    return absl::InvalidArgumentError(
        absl::StrFormat("states must be in 1..%d, got %d", kMaxStates, states));
  }
  if (symbols < kMinAlphabet || symbols > kMaxSymbols) {
    return absl::InvalidArgumentError(
        absl::StrFormat("symbols must be in %d..%d, got %d", kMinAlphabet,
                        kMaxSymbols, symbols));
  }
  return MachineSpace(states, symbols);
}

absl::uint128 MachineSpace::machines() const {
  absl::uint128 total = 1;
  const absl::uint128 limit = absl::Uint128Max() / choices();
  for (int i = 0; i < entries(); ++i) {
    if (total > limit) return absl::Uint128Max();
    total *= choices();
  }
  return total;
}

uint64_t MachineSpace::Power(int k) const {
  uint64_t p = 1;
  for (int i = 0; i < k; ++i) p *= static_cast<uint64_t>(choices());
  return p;
}

bool MachineSpace::FitsInUint64() const {
  return machines() < (absl::uint128(1) << 63);
}

}  // namespace kplan::ctm
