#include "core/automaton/automaton.h"

#include <cmath>
#include <limits>

#include "core/planning/dynamic_programming.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace kplan {
namespace {

using ::testing::HasSubstr;

// Two states, two actions: "stay" keeps the state, "flip" toggles it; flipping
// into state 1 earns 1.
AutomatonSpec TwoStates(int horizon) {
  AutomatonSpec spec;
  spec.num_states = 2;
  spec.action_names = {"stay", "flip"};
  spec.horizon = horizon;
  spec.next = {{0, 1, 1, 0}};
  spec.reward = {{0, 1, 0, 0}};
  return spec;
}

TEST(AutomatonTest, StationaryTablesApplyAtEveryTime) {
  absl::StatusOr<Automaton> m = Automaton::Create(TwoStates(3));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->steps(), 4);
  EXPECT_TRUE(m->stationary());
  EXPECT_EQ(m->Next(0, 0, 1), 1u);
  EXPECT_EQ(m->Next(3, 1, 1), 0u);
  EXPECT_EQ(m->Reward(2, 0, 1), 1.0);
  std::vector<StateId> states;
  absl::StatusOr<double> r = m->Run(0, {1, 1, 1, 0}, &states);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(*r, 2.0);
  EXPECT_EQ(states, (std::vector<StateId>{0, 1, 0, 1, 1}));
}

TEST(AutomatonTest, TimeVaryingTablesUseLayerT) {
  AutomatonSpec spec = TwoStates(1);
  spec.next = {{0, 1, 1, 0}, {1, 1, 0, 0}};
  spec.reward = {{0, 1, 0, 0}, {5, 0, 0, 0}};
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_FALSE(m->stationary());
  EXPECT_EQ(m->Next(0, 0, 0), 0u);
  EXPECT_EQ(m->Next(1, 0, 0), 1u);
  EXPECT_EQ(m->Reward(1, 0, 0), 5.0);
}

TEST(AutomatonTest, ErrorsNameTheFieldAndValue) {
  struct Case {
    void (*mutate)(AutomatonSpec&);
    const char* message;
  };
  const Case cases[] = {
      {[](AutomatonSpec& s) { s.horizon = -3; },
       "horizon must be >= 0, got -3"},
      {[](AutomatonSpec& s) { s.num_states = 0; }, "num_states must be in"},
      {[](AutomatonSpec& s) { s.action_names.clear(); },
       "action_names must have 1..64 entries, got 0"},
      {[](AutomatonSpec& s) { s.action_names[1] = "stay"; },
       "action_names[1] duplicates"},
      {[](AutomatonSpec& s) { s.action_names[0] = ""; },
       "action_names[0] must not be empty"},
      {[](AutomatonSpec& s) { s.start_state = 2; },
       "start_state must be in 0..1, got 2"},
      {[](AutomatonSpec& s) { s.next[0][2] = 7; },
       "next[0][2] (state 1, action 0) must be in 0..1, got 7"},
      {[](AutomatonSpec& s) { s.next[0].pop_back(); },
       "next[0] must have num_states * num_actions = 4 entries, got 3"},
      {[](AutomatonSpec& s) {
         s.reward[0][3] = std::numeric_limits<double>::quiet_NaN();
       },
       "reward[0][3] (state 1, action 1) must be finite"},
      {[](AutomatonSpec& s) {
         s.next.push_back(s.next[0]);
         s.reward.push_back(s.reward[0]);
       },
       "next must have 1 or horizon + 1 = 4 layers, got 2"},
      {[](AutomatonSpec& s) { s.reward.clear(); },
       "reward must have as many layers as next (1), got 0"},
      // Two layers of 2^28 states and 5 actions: refused before the
      // (wrong) layer sizes are even looked at.
      {[](AutomatonSpec& s) {
         s.num_states = 1 << 28;
         s.action_names = {"a", "b", "c", "d", "e"};
         s.horizon = 1;
         s.next.push_back(s.next[0]);
         s.reward.push_back(s.reward[0]);
       },
       "num_states * num_actions * layers must be <= 1073741824, got "
       "268435456 * 5 * 2"},
      // One layer counts once, but 2^28 * 5 is still too large.
      {[](AutomatonSpec& s) {
         s.num_states = 1 << 28;
         s.action_names = {"a", "b", "c", "d", "e"};
       },
       "num_states * num_actions * layers must be <= 1073741824, got "
       "268435456 * 5 * 1"},
      // Exactly kMaxSize passes the cap; the layers' sizes are checked next.
      {[](AutomatonSpec& s) {
         s.num_states = 1 << 27;
         s.action_names = {"a", "b", "c", "d"};
         s.horizon = 1;
         s.next.push_back(s.next[0]);
         s.reward.push_back(s.reward[0]);
       },
       "next[0] must have num_states * num_actions = 536870912 entries, got "
       "4"},
      // Finite, but four steps of 1e308 overflow: the DP would see inf.
      {[](AutomatonSpec& s) { s.reward[0][1] = 1e308; },
       "reward: the largest |reward| of each step, summed over the 4 steps, "
       "overflows"},
  };
  for (const Case& c : cases) {
    AutomatonSpec spec = TwoStates(3);
    c.mutate(spec);
    absl::StatusOr<Automaton> m = Automaton::Create(spec);
    ASSERT_FALSE(m.ok()) << c.message;
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(m.status().message(), HasSubstr(c.message));
  }
}

// The size cap counts the stored layers: a stationary automaton's horizon
// costs no table memory, so a long one is accepted.
TEST(AutomatonTest, StationaryHorizonIsNotCountedInTheSizeCap) {
  absl::StatusOr<Automaton> m = Automaton::Create(TwoStates(1 << 29));
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_TRUE(m->stationary());
  EXPECT_EQ(m->steps(), (1 << 29) + 1);
  EXPECT_EQ(m->Next(1 << 29, 0, 1), 1u);
  EXPECT_EQ(m->reward_bound(), (1 << 29) + 1.0);
}

// Action names are labels of at most kMaxActionNameBytes bytes; errors show
// them escaped and bounded (core/util/quote.h).
TEST(AutomatonTest, ActionNamesAreBoundedAndQuoted) {
  AutomatonSpec spec = TwoStates(3);
  spec.action_names[1] = std::string(Automaton::kMaxActionNameBytes, 'a');
  EXPECT_TRUE(Automaton::Create(spec).ok());

  spec.action_names[1] = std::string(Automaton::kMaxActionNameBytes + 1, 'a');
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(m.status().message(),
              HasSubstr("action_names[1] must be at most 64 bytes long, got "
                        "65 bytes"));

  spec.action_names[1] = "\n\x1b[31m" + std::string(9000, 'x');
  m = Automaton::Create(spec);
  ASSERT_FALSE(m.ok());
  EXPECT_THAT(m.status().message(), HasSubstr("got 9006 bytes"));
  EXPECT_THAT(m.status().message(), HasSubstr("\"\\n\\x1b[31mxxx"));
  EXPECT_THAT(m.status().message(), HasSubstr("...\" (9006 bytes)"));
  EXPECT_LT(m.status().message().size(), 400u);
  EXPECT_EQ(m.status().message().find('\n'), absl::string_view::npos);

  spec.action_names = {"st\"ay", "st\"ay"};
  m = Automaton::Create(spec);
  ASSERT_FALSE(m.ok());
  EXPECT_THAT(m.status().message(),
              HasSubstr("action_names[1] duplicates an earlier name, got "
                        "\"st\\\"ay\""));
}

// The largest rewards whose totals stay finite are accepted, and the DP then
// finds every optimal action (its tolerance test needs a finite best value).
TEST(AutomatonTest, HugeRewardsWithFiniteTotalsAreAccepted) {
  AutomatonSpec spec = TwoStates(3);
  spec.reward[0] = {4e307, -4e307, 4e307, 0};
  absl::StatusOr<Automaton> m = Automaton::Create(spec);
  ASSERT_TRUE(m.ok()) << m.status();
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(*m);
  ASSERT_TRUE(dp.ok()) << dp.status();
  EXPECT_DOUBLE_EQ(dp->Value(0, 0), 1.6e308);  // flip, then stay in state 1
  for (int t = 0; t <= 3; ++t) {
    for (StateId s = 0; s < 2; ++s) {
      EXPECT_NE(dp->OptimalMask(t, s), 0u) << "t " << t << ", s " << s;
    }
  }
}

TEST(AutomatonTest, RunRejectsBadInput) {
  absl::StatusOr<Automaton> m = Automaton::Create(TwoStates(1));
  ASSERT_TRUE(m.ok());
  EXPECT_THAT(m->Run(0, {0, 2}).status().message(),
              HasSubstr("actions[1] must be in 0..1, got 2"));
  EXPECT_THAT(m->Run(0, {0, 0, 0}).status().message(),
              HasSubstr("at most horizon + 1 = 2"));
  EXPECT_THAT(m->Run(5, {}).status().message(),
              HasSubstr("start must be in 0..1, got 5"));
}

}  // namespace
}  // namespace kplan
