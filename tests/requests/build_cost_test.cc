// The stored-size cap and the bytes of an automaton's tables.
#include "core/requests/build_cost.h"

#include <cstdint>

#include "core/automaton/grid_world.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

TEST(CheckStoredSizeTest, TheCapIsInclusiveAndNamesTheProduct) {
  EXPECT_TRUE(CheckStoredSize(10, 5, 2, 100, "automaton.inline").ok());
  const absl::Status s = CheckStoredSize(10, 5, 3, 100, "automaton.inline");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(),
              HasSubstr("automaton.inline has |S| * |A| * layers = 10 * 5 * 3 "
                        "= 150; this server's limit (--max_automaton_size) "
                        "is 100"));
}

TEST(CheckStoredSizeTest, AnOverflowingProductIsAboveAnyCap) {
  const int64_t big = int64_t{1} << 40;
  const absl::Status s =
      CheckStoredSize(big, big, 1, INT64_MAX, "automaton.grid");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), HasSubstr("more than 2^63"));
}

TEST(CheckStoredSizeTest, NonPositiveCountsAreLeftToTheBuild) {
  EXPECT_TRUE(CheckStoredSize(0, 5, 1, 1, "automaton.inline").ok());
  EXPECT_TRUE(CheckStoredSize(-3, 5, 1, 1, "automaton.inline").ok());
}

TEST(AutomatonBytesTest, TwelveBytesPerStateActionAndStoredLayer) {
  EXPECT_EQ(AutomatonTableBytes(25, 4, 1), 25 * 4 * 12);
  EXPECT_EQ(AutomatonTableBytes(3, 2, 5), 3 * 2 * 5 * 12);
  GridSpec room = Eval1(5, GridActions::kFour);
  absl::StatusOr<Automaton> m = MakeGridWorld(room);
  ASSERT_TRUE(m.ok()) << m.status();
  // A grid world is stationary: one layer whatever its horizon.
  EXPECT_EQ(AutomatonBytes(*m), 25 * 4 * 12);
}

}  // namespace
}  // namespace kplan
