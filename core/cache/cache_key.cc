#include "core/cache/cache_key.h"

#include <bit>

#include "absl/strings/str_cat.h"

namespace kplan {

CacheKey& CacheKey::Add(absl::string_view text) {
  absl::StrAppend(&key_, "s", text.size(), ":", text, ";");
  return *this;
}

CacheKey& CacheKey::Add(int64_t value) {
  absl::StrAppend(&key_, "i", value, ";");
  return *this;
}

CacheKey& CacheKey::Add(double value) {
  absl::StrAppend(&key_, "d", absl::Hex(std::bit_cast<uint64_t>(value)), ";");
  return *this;
}

}  // namespace kplan
