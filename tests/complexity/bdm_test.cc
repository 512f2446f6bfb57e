#include "core/complexity/bdm.h"

#include <cmath>

#include "core/complexity/ctm_table_io.h"
#include "gtest/gtest.h"
#include "support/test_tables.h"

namespace kplan {
namespace {

std::vector<Symbol> Digits(absl::string_view s, int m = 4) {
  return *ParseDigits(s, m);
}

class BdmTest : public ::testing::Test {
 protected:
  std::shared_ptr<const CtmTable> table_ = testing::MakeTestTable(4, 6, 3);
  double Ctm(absl::string_view s) { return table_->Lookup(Digits(s)); }
  double Bdm(absl::string_view s, BdmConfig c) {
    auto e = BdmEstimator::Create(table_, c);
    EXPECT_TRUE(e.ok()) << e.status();
    auto v = e->Estimate(Digits(s));
    EXPECT_TRUE(v.ok()) << v.status();
    return v.ok() ? *v : -1;
  }
};

TEST_F(BdmTest, IgnoreDropsTheTailAndCountsRawBlocks) {
  BdmConfig c{Partition::kIgnore, 3, 0, 0};
  // Blocks 012, 012, 120 (raw-distinct from 012), tail "3" dropped.
  EXPECT_DOUBLE_EQ(Bdm("0120121203", c), Ctm("012") + 1.0 + Ctm("120"));
  // "120" and "012" normalize alike, so share a CTM value but count apart.
  EXPECT_DOUBLE_EQ(Ctm("120"), Ctm("012"));
}

TEST_F(BdmTest, RecursiveKeepsTailsOfAtLeastMinLength) {
  BdmConfig c{Partition::kRecursive, 3, 2, 0};
  EXPECT_DOUBLE_EQ(Bdm("00000031", c), Ctm("000") + 1.0 + Ctm("31"));
  EXPECT_DOUBLE_EQ(Bdm("0000003", c), Ctm("000") + 1.0);  // tail 1 < 2
  c.min_length = 1;
  EXPECT_DOUBLE_EQ(Bdm("0000003", c), Ctm("000") + 1.0 + Ctm("3"));
  // Shorter than a block: the whole sequence is its own tail.
  EXPECT_DOUBLE_EQ(Bdm("21", c), Ctm("21"));
}

TEST_F(BdmTest, CorrelatedSlidesByShift) {
  BdmConfig c{Partition::kCorrelated, 3, 0, 1};
  // Windows 010, 101, 010, 101.
  EXPECT_DOUBLE_EQ(Bdm("010101", c), Ctm("010") + 1.0 + Ctm("101") + 1.0);
  c.shift = 2;  // windows at 0, 2: 010, 010
  EXPECT_DOUBLE_EQ(Bdm("010101", c), Ctm("010") + 1.0);
  c.shift = 4;  // windows at 0 only (4 + 3 > 6)
  EXPECT_DOUBLE_EQ(Bdm("010101", c), Ctm("010"));
}

TEST_F(BdmTest, BreakdownListsDistinctBlocksInOrderOfFirstOccurrence) {
  auto e = BdmEstimator::Create(table_, {Partition::kRecursive, 2, 1, 0});
  ASSERT_TRUE(e.ok());
  std::vector<BdmTerm> terms;
  auto v = e->Estimate(Digits("3300331"), &terms);
  ASSERT_TRUE(v.ok());
  ASSERT_EQ(terms.size(), 3u);
  EXPECT_EQ(terms[0].block, "33");
  EXPECT_EQ(terms[0].count, 2u);
  EXPECT_EQ(terms[1].block, "00");
  EXPECT_EQ(terms[1].count, 1u);
  EXPECT_EQ(terms[2].block, "1");
  double sum = 0;
  for (const BdmTerm& t : terms) sum += t.ctm_bits + std::log2(t.count);
  EXPECT_NEAR(sum, *v, 1e-12);
}

TEST_F(BdmTest, ValidatesConfigAndInput) {
  auto status_of = [&](BdmConfig c) {
    return BdmEstimator::Create(table_, c).status();
  };
  auto bad_block = status_of({Partition::kIgnore, 7, 0, 0});
  EXPECT_EQ(bad_block.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(bad_block.message().find("block must be in 1..6"),
            absl::string_view::npos)
      << bad_block;
  EXPECT_NE(bad_block.message().find("got 7"), absl::string_view::npos);
  auto bad_min = status_of({Partition::kRecursive, 3, 4, 0});
  EXPECT_NE(bad_min.message().find("min_length"), absl::string_view::npos);
  auto bad_shift = status_of({Partition::kCorrelated, 3, 0, 0});
  EXPECT_NE(bad_shift.message().find("shift must be >= 1"),
            absl::string_view::npos);
  EXPECT_TRUE(status_of({Partition::kIgnore, 3, 0, 0}).ok());

  auto e = BdmEstimator::Create(table_, {Partition::kIgnore, 3, 0, 0});
  ASSERT_TRUE(e.ok());
  const Symbol outside[] = {0, 1, 4};
  auto v = e->Estimate(outside);
  EXPECT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(v.status().message().find("symbol 4 at position 2"),
            absl::string_view::npos)
      << v.status();
  auto short_seq = e->Estimate(Digits("01"));
  ASSERT_TRUE(short_seq.ok());
  EXPECT_EQ(*short_seq, 0.0);  // no block, as PyBDM
  EXPECT_EQ(e->Estimate({}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(PartitionTest, NamesRoundTrip) {
  for (Partition p :
       {Partition::kIgnore, Partition::kRecursive, Partition::kCorrelated}) {
    EXPECT_EQ(*ParsePartition(PartitionName(p)), p);
  }
  auto bad = ParsePartition("sliding");
  EXPECT_NE(bad.status().message().find("\"sliding\""),
            absl::string_view::npos);
}

}  // namespace
}  // namespace kplan
