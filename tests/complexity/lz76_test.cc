#include "core/complexity/lz76.h"

#include "gtest/gtest.h"

namespace kplan {
namespace {

uint32_t Lz(absl::string_view digits, int m = 2) {
  return Lz76Complexity(*ParseDigits(digits, m));
}

TEST(Lz76Test, KasparSchusterExamples) {
  // The paper's worked example: 0 | 001 | 10 | 100 | 1000 | 101.
  EXPECT_EQ(Lz("0001101001000101"), 6u);
  EXPECT_EQ(Lz(""), 0u);
  EXPECT_EQ(Lz("0"), 1u);
  EXPECT_EQ(Lz("00000000"), 2u);  // 0 | 0000000
  EXPECT_EQ(Lz("01010101"), 3u);  // 0 | 1 | 010101
  EXPECT_EQ(Lz("0123", 4), 4u);
}

TEST(Lz76Test, RandomIsMoreComplexThanPeriodic) {
  EXPECT_LT(Lz("000111000111000111000111"), Lz("010011101011000101110100"));
}

TEST(Lz76Test, EstimatorValidates) {
  Lz76Estimator e(3);
  EXPECT_EQ(e.alphabet(), 3);
  EXPECT_DOUBLE_EQ(*e.Estimate(*ParseDigits("0120", 3)), 4.0);  // 0|1|2|0
  EXPECT_EQ(e.Estimate({}).status().code(), absl::StatusCode::kInvalidArgument);
  const Symbol bad[] = {0, 3};
  EXPECT_NE(e.Estimate(bad).status().message().find("symbol 3 at position 1"),
            absl::string_view::npos);
}

}  // namespace
}  // namespace kplan
