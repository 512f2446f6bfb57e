// FuzzInput: decodes a fuzzer's byte string into small integers, doubles and
// choices. Reads past the end return zeros, so every byte string decodes to
// some input and the fuzzer never has to guess a length. Also FUZZ_CHECK,
// which turns a broken invariant into a crash libFuzzer reports.
#ifndef KPLAN_TESTS_FUZZ_FUZZ_INPUT_H_
#define KPLAN_TESTS_FUZZ_FUZZ_INPUT_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

// Invariant checks stay on in every build type: they are the oracle.
#define FUZZ_CHECK(cond)                                               \
  do {                                                                 \
    if (!(cond)) {                                                     \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK failed: %s\n", __FILE__, \
                   __LINE__, #cond);                                   \
      std::abort();                                                    \
    }                                                                  \
  } while (false)

// Defines libFuzzer's entry point (also called by replay_main.cc) to decode
// the bytes as a FuzzInput and run `fn(FuzzInput&)`, a function of namespace
// kplan::fuzz. Every input is kept for the corpus.
#define KPLAN_FUZZ_ENTRY_POINT(fn)                                          \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
    ::kplan::fuzz::FuzzInput in(data, size);                                \
    ::kplan::fuzz::fn(in);                                                  \
    return 0;                                                               \
  }

// The same for an absl::Status or StatusOr, printing the status.
#define FUZZ_CHECK_OK(expr)                                                   \
  do {                                                                        \
    const auto& fuzz_status_ = (expr);                                        \
    if (!fuzz_status_.ok()) {                                                 \
      std::fprintf(stderr, "%s:%d: FUZZ_CHECK_OK failed: %s: %s\n", __FILE__, \
                   __LINE__, #expr,                                           \
                   ::kplan::fuzz::StatusText(fuzz_status_).c_str());          \
      std::abort();                                                           \
    }                                                                         \
  } while (false)

namespace kplan::fuzz {

inline std::string StatusText(const absl::Status& s) { return s.ToString(); }
template <typename T>
std::string StatusText(const absl::StatusOr<T>& s) {
  return s.status().ToString();
}

// |a - b| within a relative (large values) or absolute (small) tolerance.
inline bool Near(double a, double b, double tolerance = 1e-9) {
  return std::fabs(a - b) <=
         tolerance * std::max({1.0, std::fabs(a), std::fabs(b)});
}

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  size_t remaining() const { return size_ - pos_; }

  uint8_t Byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  bool Bool() { return Byte() & 1; }
  // Little-endian. The reads are separate statements: operands of | are
  // unsequenced, and every compiler must decode an input the same way.
  uint16_t U16() {
    const uint16_t low = Byte();
    return static_cast<uint16_t>(low | Byte() << 8);
  }
  uint32_t U32() {
    const uint32_t low = U16();
    return low | static_cast<uint32_t>(U16()) << 16;
  }

  // In lo..hi (inclusive; lo if hi <= lo), from one byte when the range
  // fits in one, else two or four.
  int Range(int lo, int hi) {
    if (hi <= lo) return lo;
    const uint64_t span = static_cast<uint64_t>(int64_t{hi} - lo) + 1;
    const uint64_t raw = span <= 256 ? Byte() : span <= 65536 ? U16() : U32();
    return static_cast<int>(lo + static_cast<int64_t>(raw % span));
  }

  // Usually Range(lo, hi); one time in 32 any 32-bit value, to reach the
  // range checks.
  int RangeOrAny(int lo, int hi) {
    if ((Byte() & 31) == 31) return static_cast<int>(U32());
    return Range(lo, hi);
  }

  // Small multiples of 1/8 in [-12.5, 12.375], small integers, and now and
  // then a value a validator must refuse or survive (NaN, infinities,
  // extremes, negative zero).
  double Double() {
    const uint8_t b = Byte();
    if (b < 200) return (static_cast<int>(b) - 100) / 8.0;
    if (b < 248) return static_cast<double>(b % 4);
    switch (b) {
      case 248:
        return std::numeric_limits<double>::quiet_NaN();
      case 249:
        return std::numeric_limits<double>::infinity();
      case 250:
        return -std::numeric_limits<double>::infinity();
      case 251:
        return std::numeric_limits<double>::max();
      case 252:
        return std::numeric_limits<double>::denorm_min();
      case 253:
        return -0.0;
      case 254:
        return 1e15;
      default: {
        double d;
        const uint64_t low = U32();
        const uint64_t bits = low | static_cast<uint64_t>(U32()) << 32;
        std::memcpy(&d, &bits, sizeof(d));
        return d;
      }
    }
  }

  // All bytes not read yet.
  absl::string_view Rest() {
    const absl::string_view rest(reinterpret_cast<const char*>(data_) + pos_,
                                 size_ - pos_);
    pos_ = size_;
    return rest;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace kplan::fuzz

#endif  // KPLAN_TESTS_FUZZ_FUZZ_INPUT_H_
