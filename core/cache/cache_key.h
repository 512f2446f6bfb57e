// CacheKey: the one way keys for a SharedCache are built.
//
// A key is a sequence of typed fields, each written unambiguously: strings
// length-prefixed (a table name may contain any byte, "|" included),
// integers in decimal, doubles as the hex of their IEEE-754 bits, so two
// limits one ulp apart never share an entry (formatting with a few
// significant digits once made two different requests share an answer).
// -0.0 and +0.0 are distinct keys; that only costs a cache miss.
#ifndef KPLAN_CORE_CACHE_CACHE_KEY_H_
#define KPLAN_CORE_CACHE_CACHE_KEY_H_

#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace kplan {

class CacheKey {
 public:
  explicit CacheKey(absl::string_view kind) { Add(kind); }

  CacheKey& Add(absl::string_view text);
  CacheKey& Add(const char* text) { return Add(absl::string_view(text)); }
  CacheKey& Add(int64_t value);
  CacheKey& Add(int value) { return Add(int64_t{value}); }
  CacheKey& Add(uint32_t value) { return Add(int64_t{value}); }
  CacheKey& Add(double value);

  const std::string& str() const { return key_; }

 private:
  std::string key_;
};

}  // namespace kplan

#endif  // KPLAN_CORE_CACHE_CACHE_KEY_H_
