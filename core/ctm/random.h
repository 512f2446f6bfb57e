// Deterministic random numbers for sampled CTM runs.
//
// xoshiro256** seeded through SplitMix64 from (seed, stream id), and an
// unbiased bounded draw (Lemire's multiply-and-reject). Both are fully
// specified here, so a sampled table is reproducible on any platform and
// standard library, which std:: distributions do not promise.
//
// A Rng is a value; not thread-safe (one per thread or per stream).
#ifndef KPLAN_CORE_CTM_RANDOM_H_
#define KPLAN_CORE_CTM_RANDOM_H_

#include <cstdint>

namespace kplan::ctm {

inline uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  // Independent streams for different (seed, stream) pairs.
  Rng(uint64_t seed, uint64_t stream) {
    uint64_t a = seed;
    uint64_t b = stream ^ 0x6A09E667F3BCC909ULL;
    uint64_t mix = SplitMix64(a) ^ (SplitMix64(b) * 0xD1B54A32D192ED03ULL);
    for (uint64_t& word : s_) word = SplitMix64(mix);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, range). REQUIRES: 1 <= range < 2^32.
  uint32_t Below(uint32_t range) {
    uint64_t product = (Next() >> 32) * range;
    uint32_t low = static_cast<uint32_t>(product);
    if (low < range) {
      const uint32_t threshold = static_cast<uint32_t>(-range) % range;
      while (low < threshold) {
        product = (Next() >> 32) * range;
        low = static_cast<uint32_t>(product);
      }
    }
    return static_cast<uint32_t>(product >> 32);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  uint64_t s_[4];
};

}  // namespace kplan::ctm

#endif  // KPLAN_CORE_CTM_RANDOM_H_
