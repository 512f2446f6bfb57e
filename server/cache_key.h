// CacheKey: the one way the server builds keys for its shared caches.
//
// A key is a sequence of typed fields, each written unambiguously: strings
// length-prefixed (a table name may contain any byte, "|" included),
// integers in decimal, doubles as the hex of their IEEE-754 bits, so two
// limits one ulp apart never share an entry (formatting with a few
// significant digits once made two different requests share an answer).
// -0.0 and +0.0 are distinct keys; that only costs a cache miss.
#ifndef KPLAN_SERVER_CACHE_KEY_H_
#define KPLAN_SERVER_CACHE_KEY_H_

#include <bit>
#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/complexity/bdm.h"
#include "core/complexity/ctm_table.h"

namespace kplan::server {

class CacheKey {
 public:
  explicit CacheKey(absl::string_view kind) { Add(kind); }

  CacheKey& Add(absl::string_view text) {
    absl::StrAppend(&key_, "s", text.size(), ":", text, ";");
    return *this;
  }
  CacheKey& Add(const char* text) { return Add(absl::string_view(text)); }
  CacheKey& Add(int64_t value) {
    absl::StrAppend(&key_, "i", value, ";");
    return *this;
  }
  CacheKey& Add(int value) { return Add(int64_t{value}); }
  CacheKey& Add(uint32_t value) { return Add(int64_t{value}); }
  CacheKey& Add(double value) {
    absl::StrAppend(&key_, "d", absl::Hex(std::bit_cast<uint64_t>(value)), ";");
    return *this;
  }
  // The table's name and the BDM configuration.
  CacheKey& Add(const CtmTable& table, const BdmConfig& config) {
    return Add(table.name())
        .Add(PartitionName(config.partition))
        .Add(config.block)
        .Add(config.min_length)
        .Add(config.shift);
  }

  const std::string& str() const { return key_; }

 private:
  std::string key_;
};

}  // namespace kplan::server

#endif  // KPLAN_SERVER_CACHE_KEY_H_
