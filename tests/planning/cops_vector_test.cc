// COPS paper mode against the shared reference vector cops-grid10-b4.json.
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/planning/plan_search.h"
#include "gtest/gtest.h"
#include "planning_test_util.h"

namespace kplan {
namespace {

using testing::Digits;
using testing::MakeGrid;
using testing::ReadCopsVector;
using testing::SharedB4Table;
using testing::SharedDir;
using testing::VectorEntry;

TEST(CopsVectorTest, ReproducesGrid10B4) {
  if (SharedDir().empty())
    GTEST_SKIP() << "shared data directory not found "
                    "(set KPLAN_SHARED_DIR)";
  std::shared_ptr<const CtmTable> table = SharedB4Table();
  ASSERT_NE(table, nullptr) << "could not load ctm/ctm-b4-d12.tsv";
  const std::vector<VectorEntry> expected =
      ReadCopsVector(SharedDir() + "/vectors/cops-grid10-b4.json");
  ASSERT_EQ(expected.size(), 30u);

  SearchOptions options;
  options.mode = SearchMode::kCopsPaper;
  options.max_results = 30;
  auto search = PlanSearch::Create(MakeGrid(Eval1(10, GridActions::kFour)),
                                   table, options);
  ASSERT_TRUE(search.ok()) << search.status();
  std::vector<PlanResult> found;
  while (std::optional<PlanResult> r = (*search)->Next()) {
    found.push_back(*std::move(r));
  }
  EXPECT_EQ((*search)->stop_reason(), StopReason::kFoundK);
  ASSERT_EQ(found.size(), 30u);

  for (size_t i = 0; i < found.size(); ++i) {
    EXPECT_EQ(found[i].rank, static_cast<int64_t>(i + 1));
    EXPECT_NEAR(found[i].complexity, expected[i].complexity, 1e-4)
        << "rank " << i + 1 << ": " << Digits(found[i].actions);
    EXPECT_EQ(found[i].reward, 1.0);
    EXPECT_EQ(found[i].states.size(), 19u);
    if (i > 0) {
      EXPECT_GE(found[i].nodes_expanded, found[i - 1].nodes_expanded);
    }
  }
  // Groups of equal complexity: every group but the last must match as sets.
  std::map<long, std::set<std::string>> want, got;
  for (const VectorEntry& e : expected) {
    want[std::lround(e.complexity * 1e4)].insert(e.actions);
  }
  for (const PlanResult& r : found) {
    got[std::lround(r.complexity * 1e4)].insert(Digits(r.actions));
  }
  ASSERT_EQ(want.size(), got.size());
  const long last = want.rbegin()->first;
  for (const auto& [key, members] : want) {
    if (key == last) {
      EXPECT_EQ(got[key].size(), members.size());
      continue;
    }
    EXPECT_EQ(got[key], members) << "group " << key / 1e4;
  }
}

}  // namespace
}  // namespace kplan
