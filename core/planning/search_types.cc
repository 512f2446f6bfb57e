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

}  // namespace kplan
