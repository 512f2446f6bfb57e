// EstimatorRequest's defaults and messages.
#include "core/requests/estimator_request.h"

#include <vector>

#include "core/complexity/symbols.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

// test-b2 (lengths 1..13) and test-b4 (lengths 1..6).
CtmTableSet Tables() {
  CtmTableSet set;
  if (!set.Add(testing::MakeTestTable(4, 6)).ok()) std::abort();
  if (!set.Add(testing::MakeTestTable(2, 13)).ok()) std::abort();
  return set;
}

EstimatorRequest Bdm(absl::string_view table) {
  EstimatorRequest r;
  r.table = table;
  return r;
}

TEST(EstimatorRequestTest, BdmDefaultsFollowTheTable) {
  const CtmTableSet tables = Tables();
  absl::StatusOr<BuiltEstimator> short_table =
      BuildEstimator(Bdm("test-b4"), tables);
  ASSERT_TRUE(short_table.ok()) << short_table.status();
  ASSERT_NE(short_table->bdm, nullptr);
  EXPECT_EQ(short_table->estimator.get(), short_table->bdm);
  EXPECT_EQ(short_table->table->name(), "test-b4");
  // The table's max length when shorter than kDefaultBlock.
  EXPECT_EQ(short_table->bdm->config().block, 6);
  EXPECT_EQ(short_table->bdm->config().min_length, kDefaultMinLength);
  EXPECT_EQ(short_table->bdm->config().shift, kDefaultShift);
  EXPECT_EQ(short_table->bdm->config().partition, Partition::kRecursive);

  absl::StatusOr<BuiltEstimator> long_table =
      BuildEstimator(Bdm("test-b2"), tables);
  ASSERT_TRUE(long_table.ok());
  EXPECT_EQ(long_table->bdm->config().block, kDefaultBlock);

  EstimatorRequest one = Bdm("test-b4");
  one.block = 1;
  one.partition = Partition::kCorrelated;
  absl::StatusOr<BuiltEstimator> given = BuildEstimator(one, tables);
  ASSERT_TRUE(given.ok()) << given.status();
  EXPECT_EQ(given->bdm->config().block, 1);
  // min_length never exceeds the block.
  EXPECT_EQ(given->bdm->config().min_length, 1);
  EXPECT_EQ(given->bdm->config().partition, Partition::kCorrelated);
}

TEST(EstimatorRequestTest, BdmMessagesNameTheField) {
  const CtmTableSet tables = Tables();
  EXPECT_EQ(BuildEstimator(Bdm(""), tables).status().message(),
            "estimator.table is required for BDM; loaded tables: test-b2, "
            "test-b4");
  EXPECT_EQ(BuildEstimator(Bdm("nope"), tables).status().message(),
            "estimator.table \"nope\" is not loaded; loaded tables: test-b2, "
            "test-b4");
  EXPECT_EQ(BuildEstimator(Bdm("x"), CtmTableSet()).status().message(),
            "estimator.table \"x\" is not loaded; loaded tables: (none)");
  EstimatorRequest alphabet = Bdm("test-b4");
  alphabet.alphabet = 5;
  EXPECT_EQ(BuildEstimator(alphabet, tables).status().message(),
            "estimator.alphabet 5 does not match table test-b4 (alphabet 4)");
  EstimatorRequest block = Bdm("test-b4");
  block.block = 7;
  const absl::Status s = BuildEstimator(block, tables).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("estimator.block must be in 1..6"));
  EXPECT_THAT(s.message(), HasSubstr("got 7"));
}

TEST(EstimatorRequestTest, Lz76TakesTheLargestAlphabetUnlessGiven) {
  const CtmTableSet tables = Tables();
  EstimatorRequest r;
  r.kind = EstimatorKind::kLz76;
  absl::StatusOr<BuiltEstimator> lz = BuildEstimator(r, tables);
  ASSERT_TRUE(lz.ok()) << lz.status();
  EXPECT_EQ(lz->bdm, nullptr);
  EXPECT_EQ(lz->table, nullptr);
  EXPECT_EQ(lz->estimator->alphabet(), kMaxAlphabet);
  r.alphabet = 3;
  absl::StatusOr<BuiltEstimator> three = BuildEstimator(r, tables);
  ASSERT_TRUE(three.ok());
  EXPECT_EQ(three->estimator->alphabet(), 3);
  r.alphabet = 12;
  EXPECT_EQ(BuildEstimator(r, tables).status().message(),
            "estimator.alphabet must be in 2..9, got 12");
}

}  // namespace
}  // namespace kplan
