#include "core/complexity/incremental_bdm.h"

#include <random>

#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

struct Param {
  int alphabet;
  BdmConfig config;
};

class IncrementalBdmTest : public ::testing::TestWithParam<Param> {};

std::vector<Symbol> RandomSequence(std::mt19937& rng, int m, int n,
                                   bool low_entropy) {
  std::vector<Symbol> s(n);
  std::uniform_int_distribution<int> sym(0, m - 1);
  std::bernoulli_distribution repeat(0.8);
  for (int i = 0; i < n; ++i) {
    s[i] = (low_entropy && i > 0 && repeat(rng)) ? s[i - 1] : sym(rng);
  }
  return s;
}

TEST_P(IncrementalBdmTest, CostEqualsBatchBdmOnEveryPrefix) {
  const Param& p = GetParam();
  auto table = testing::MakeTestTable(p.alphabet, 8, 11, 7);
  auto batch = BdmEstimator::Create(table, p.config);
  auto inc = IncrementalBdm::Create(table, p.config);
  ASSERT_TRUE(batch.ok() && inc.ok());
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    // Low-entropy sequences repeat blocks, exercising the counts.
    auto seq = RandomSequence(rng, p.alphabet, 1 + trial % 90, trial % 2 == 0);
    BdmPrefix prefix = inc->Empty();
    EXPECT_EQ(inc->Cost(prefix), 0);
    for (size_t i = 0; i < seq.size(); ++i) {
      prefix = inc->Extend(prefix, seq[i]);
      ASSERT_EQ(prefix.length, i + 1);
      const double want =
          batch->EstimateUnchecked(absl::MakeConstSpan(seq.data(), i + 1));
      ASSERT_NEAR(inc->Cost(prefix), want, 1e-9)
          << "trial " << trial << " prefix length " << i + 1;
    }
  }
}

TEST_P(IncrementalBdmTest, LowerBoundsNeverExceedAnyExtension) {
  const Param& p = GetParam();
  auto table = testing::MakeTestTable(p.alphabet, 8, 5);
  auto batch = BdmEstimator::Create(table, p.config);
  auto inc = IncrementalBdm::Create(table, p.config);
  ASSERT_TRUE(batch.ok() && inc.ok());
  std::mt19937 rng(7);
  int strict = 0;  // how often the final-length bound beats the plain one
  for (int trial = 0; trial < 300; ++trial) {
    const int total = 2 + trial % 60;
    auto seq = RandomSequence(rng, p.alphabet, total, trial % 3 == 0);
    std::uniform_int_distribution<int> cut(0, total);
    const int k = cut(rng);
    BdmPrefix prefix = inc->Empty();
    for (int i = 0; i < k; ++i) prefix = inc->Extend(prefix, seq[i]);
    const double plain = inc->LowerBound(prefix);
    const double sharp = inc->LowerBound(prefix, total);
    EXPECT_GE(sharp, plain - 1e-12);
    if (sharp > plain + 1e-9) ++strict;
    // Several random completions of the same prefix to `total` symbols.
    for (int c = 0; c < 5; ++c) {
      auto tail = RandomSequence(rng, p.alphabet, total - k, c % 2 == 0);
      std::vector<Symbol> full(seq.begin(), seq.begin() + k);
      full.insert(full.end(), tail.begin(), tail.end());
      const double bdm = batch->EstimateUnchecked(full);
      ASSERT_LE(sharp, bdm + 1e-9) << "trial " << trial;
      ASSERT_LE(plain, bdm + 1e-9);
      ASSERT_LE(plain, inc->Cost(prefix) + 1e-12);
    }
  }
  EXPECT_GT(strict, 0) << "the final-length bound should add something";
}

INSTANTIATE_TEST_SUITE_P(
    Partitions, IncrementalBdmTest,
    ::testing::Values(Param{2, {Partition::kRecursive, 8, 2, 0}},
                      Param{4, {Partition::kRecursive, 5, 1, 0}},
                      Param{5, {Partition::kRecursive, 4, 3, 0}},
                      Param{9, {Partition::kRecursive, 3, 2, 0}},
                      Param{3, {Partition::kIgnore, 6, 0, 0}},
                      Param{4, {Partition::kCorrelated, 4, 0, 1}},
                      Param{2, {Partition::kCorrelated, 8, 0, 3}},
                      Param{3, {Partition::kCorrelated, 3, 0, 5}}));

TEST(IncrementalBdmChainTest, SharedChainGrowsOncePerCompletedBlock) {
  auto table = testing::MakeTestTable(2, 4);
  auto inc = IncrementalBdm::Create(table, {Partition::kRecursive, 4, 2, 0});
  ASSERT_TRUE(inc.ok());
  BdmPrefix root = inc->Empty();
  for (int i = 0; i < 4; ++i) root = inc->Extend(root, 0);
  EXPECT_EQ(inc->chain_size(), 1u);
  // Two children share the completed block; extending each adds nothing.
  BdmPrefix a = inc->Extend(root, 0), b = inc->Extend(root, 1);
  EXPECT_EQ(inc->chain_size(), 1u);
  EXPECT_EQ(a.chain, b.chain);
}

}  // namespace
}  // namespace kplan
