// Fuzzes the grid-world generator (MakeGridWorld, Eval1, ParseGridActions)
// with arbitrary parameters: sizes, action sets, start, goals, obstacles and
// horizons, in range and far out of it.
//
// For every world that builds it checks the generator's contract: |S| and
// |A| match, moves go where the action says or stay put (at a wall, an
// obstacle or a corner a diagonal would cut), obstacles are never entered,
// rewards are 1 exactly for moves into a goal, and the dynamic programming
// values are in 0..T+1.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/automaton/grid_world.h"
#include "core/planning/dynamic_programming.h"
#include "fuzz/fuzz_input.h"

namespace kplan::fuzz {
namespace {

// Worlds up to this |S| * |A| * (T + 1) are built and solved; larger ones
// that the core accepts (one stationary layer: |S| * |A| up to
// Automaton::kMaxSize, whatever T) are skipped as slow, while larger ones
// still must be refused without building anything.
constexpr int64_t kMaxBuiltSize = int64_t{1} << 16;

// The action order restated independently of core/automaton/grid_world.cc
// on purpose: it is the oracle the built transitions are checked against.
struct Delta {
  int dx, dy;
};

std::vector<Delta> DeltasOf(GridActions actions) {
  const Delta right{1, 0}, down{0, 1}, left{-1, 0}, up{0, -1}, stay{0, 0},
      dr{1, 1}, dl{-1, 1}, ul{-1, -1}, ur{1, -1};
  switch (actions) {
    case GridActions::kFour:
      return {right, down, left, up};
    case GridActions::kFive:
      return {right, down, left, up, stay};
    case GridActions::kEight:
      return {right, down, left, up, dr, dl, ul, ur};
    case GridActions::kNine:
      return {right, down, left, up, stay, dr, dl, ul, ur};
  }
  return {};
}

Cell ReadCell(FuzzInput& in, const GridSpec& spec) {
  Cell c;
  c.x = in.RangeOrAny(0, std::min(spec.width, 1000) + 1);
  c.y = in.RangeOrAny(0, std::min(spec.height, 1000) + 1);
  return c;
}

void CheckWorld(const GridSpec& spec, const Automaton& m) {
  const std::vector<Delta> deltas = DeltasOf(spec.actions);
  FUZZ_CHECK(m.num_states() == spec.width * spec.height);
  FUZZ_CHECK(m.num_actions() == static_cast<int>(deltas.size()));
  FUZZ_CHECK(m.horizon() == spec.horizon);
  FUZZ_CHECK(m.start_state() == GridState(spec, spec.start));
  FUZZ_CHECK(m.stationary());
  std::vector<bool> blocked(m.num_states()), goal(m.num_states());
  for (Cell c : spec.obstacles) blocked[GridState(spec, c)] = true;
  for (Cell c : spec.goals) goal[GridState(spec, c)] = true;
  for (int s = 0; s < m.num_states(); ++s) {
    const Cell c = GridCell(spec, s);
    FUZZ_CHECK(GridState(spec, c) == static_cast<StateId>(s));
    for (int a = 0; a < m.num_actions(); ++a) {
      const StateId next = m.Next(0, s, a);
      FUZZ_CHECK(next < static_cast<StateId>(m.num_states()));
      const Cell to{c.x + deltas[a].dx, c.y + deltas[a].dy};
      const bool inside =
          to.x >= 1 && to.x <= spec.width && to.y >= 1 && to.y <= spec.height;
      auto free = [&](Cell d) {
        return d.x >= 1 && d.x <= spec.width && d.y >= 1 &&
               d.y <= spec.height && !blocked[GridState(spec, d)];
      };
      // No cutting corners: a diagonal needs both cells it passes free.
      const bool diagonal = deltas[a].dx != 0 && deltas[a].dy != 0;
      const bool moves = inside && free(to) &&
                         (!diagonal || (free({c.x + deltas[a].dx, c.y}) &&
                                        free({c.x, c.y + deltas[a].dy})));
      FUZZ_CHECK(next ==
                 (moves ? GridState(spec, to) : static_cast<StateId>(s)));
      if (!blocked[s]) FUZZ_CHECK(!blocked[next]);
      FUZZ_CHECK(m.Reward(0, s, a) == (goal[next] ? 1.0 : 0.0));
    }
  }
  absl::StatusOr<DpSolution> dp = DpSolution::Solve(m);
  FUZZ_CHECK_OK(dp);
  const double v0 = dp->Value(0, m.start_state());
  FUZZ_CHECK(v0 >= 0 && v0 <= m.steps());
}

// One input: the entry point below runs it.
void FuzzOne(FuzzInput& in) {
  GridSpec spec;
  const uint8_t kind = in.Byte();
  const int action_code = in.Byte() % 5;  // 4: an unknown action set
  const std::string action_names[] = {"4", "5", "8", "9", "7"};
  const absl::StatusOr<GridActions> parsed =
      ParseGridActions(action_names[action_code]);
  FUZZ_CHECK(parsed.ok() == (action_code < 4));
  const GridActions actions = parsed.ok() ? *parsed : GridActions::kFive;
  if (kind % 4 == 0) {
    spec = Eval1(in.Range(2, 40), actions);
  } else {
    spec.actions = actions;
    // Small rooms mostly; now and then 16-bit sides (up to 2^32 cells) or
    // any 32-bit value, to reach the size checks.
    const bool large = kind % 4 == 3;
    spec.width = large ? in.U16() : in.RangeOrAny(-1, 24);
    spec.height = large ? in.U16() : in.RangeOrAny(-1, 24);
    spec.horizon = in.RangeOrAny(-2, 40);
    spec.start = ReadCell(in, spec);
    spec.goals.clear();
    for (int i = in.Range(0, 4); i > 0; --i) {
      spec.goals.push_back(ReadCell(in, spec));
    }
    for (int i = in.Range(0, 24); i > 0; --i) {
      spec.obstacles.push_back(ReadCell(in, spec));
    }
  }
  const int64_t cells = int64_t{spec.width} * spec.height;
  if (spec.width >= 1 && spec.height >= 1 && spec.horizon >= 0 &&
      cells <= Automaton::kMaxStates) {
    // No overflow: cells <= 2^28, actions <= 9, horizon + 1 <= 2^31.
    const int64_t stored = cells * GridActionCount(spec.actions);
    const int64_t entries = stored * (int64_t{spec.horizon} + 1);
    if (entries > kMaxBuiltSize && stored <= Automaton::kMaxSize) {
      return;  // valid but slow: skipped (see kMaxBuiltSize)
    }
  }
  absl::StatusOr<Automaton> world = MakeGridWorld(spec);
  if (!world.ok()) {
    FUZZ_CHECK(world.status().code() == absl::StatusCode::kInvalidArgument);
    return;
  }
  CheckWorld(spec, *world);
}

}  // namespace
}  // namespace kplan::fuzz

KPLAN_FUZZ_ENTRY_POINT(FuzzOne)
