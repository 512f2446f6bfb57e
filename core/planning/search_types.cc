#include "core/planning/search_types.h"

namespace kplan {

std::string_view StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kFoundK:
      return "found_k";
    case StopReason::kExhausted:
      return "exhausted";
    case StopReason::kNodeLimit:
      return "node_limit";
    case StopReason::kMemoryLimit:
      return "memory_limit";
    case StopReason::kDeadline:
      return "deadline";
    case StopReason::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

StopReason StopReasonOf(const absl::Status& status) {
  if (absl::IsDeadlineExceeded(status)) return StopReason::kDeadline;
  if (absl::IsResourceExhausted(status)) return StopReason::kMemoryLimit;
  return StopReason::kCancelled;
}

}  // namespace kplan
