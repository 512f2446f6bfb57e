#include "core/automaton/grid_world.h"

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/util/quote.h"

namespace kplan {
namespace {

constexpr GridMove kRight{"right", 1, 0};
constexpr GridMove kDown{"down", 0, 1};
constexpr GridMove kLeft{"left", -1, 0};
constexpr GridMove kUp{"up", 0, -1};
constexpr GridMove kStay{"stay", 0, 0};
constexpr GridMove kDownRight{"down-right", 1, 1};
constexpr GridMove kDownLeft{"down-left", -1, 1};
constexpr GridMove kUpLeft{"up-left", -1, -1};
constexpr GridMove kUpRight{"up-right", 1, -1};

bool InRoom(const GridSpec& spec, Cell c) {
  return c.x >= 1 && c.x <= spec.width && c.y >= 1 && c.y <= spec.height;
}

// In the room and not an obstacle.
bool IsFree(const GridSpec& spec, const std::vector<bool>& blocked, Cell c) {
  return InRoom(spec, c) && !blocked[GridState(spec, c)];
}

absl::Status CheckCell(const GridSpec& spec, Cell c, const std::string& field) {
  if (!InRoom(spec, c)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s must lie in the %dx%d room (1-based), got (%d,%d)",
                        field, spec.width, spec.height, c.x, c.y));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<GridActions> ParseGridActions(absl::string_view name) {
  if (name == "4") return GridActions::kFour;
  if (name == "5") return GridActions::kFive;
  if (name == "8") return GridActions::kEight;
  if (name == "9") return GridActions::kNine;
  return absl::InvalidArgumentError(absl::StrFormat(
      "grid actions must be one of 4, 5, 8, 9, got %s", Quote(name)));
}

std::vector<GridMove> GridMoves(GridActions actions) {
  switch (actions) {
    case GridActions::kFour:
      return {kRight, kDown, kLeft, kUp};
    case GridActions::kFive:
      return {kRight, kDown, kLeft, kUp, kStay};
    case GridActions::kEight:
      return {kRight,     kDown,     kLeft,   kUp,
              kDownRight, kDownLeft, kUpLeft, kUpRight};
    case GridActions::kNine:
      return {kRight,     kDown,     kLeft,   kUp,     kStay,
              kDownRight, kDownLeft, kUpLeft, kUpRight};
  }
  return {};
}

int GridActionCount(GridActions actions) {
  return static_cast<int>(GridMoves(actions).size());
}

GridSpec Eval1(int n, GridActions actions) {
  GridSpec spec;
  spec.width = n;
  spec.height = n;
  spec.actions = actions;
  spec.start = {1, 1};
  spec.goals = {{n, n}};
  spec.horizon = 2 * (n - 1) - 1;
  return spec;
}

GridSpec Eval2Corner(GridActions actions) {
  GridSpec spec = Eval1(60, actions);
  spec.horizon = 119;
  return spec;
}

GridSpec Eval2Center(GridActions actions) {
  GridSpec spec = Eval2Corner(actions);
  spec.goals = {{30, 30}};
  return spec;
}

absl::StatusOr<std::vector<bool>> GridBlockedCells(const GridSpec& spec) {
  if (spec.width < 1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("width must be >= 1, got %d", spec.width));
  }
  if (spec.height < 1) {
    return absl::InvalidArgumentError(
        absl::StrFormat("height must be >= 1, got %d", spec.height));
  }
  if (int64_t{spec.width} * spec.height > Automaton::kMaxStates) {
    return absl::InvalidArgumentError(
        absl::StrFormat("width * height must be <= %d, got %d * %d",
                        Automaton::kMaxStates, spec.width, spec.height));
  }
  const int cells = spec.width * spec.height;
  const int m = GridActionCount(spec.actions);
  // The tables are stationary: one layer of |S| * |A| entries, whatever the
  // horizon (Automaton::Create() counts the same way). Checked here, before
  // MakeGridWorld() fills them, or a large room would allocate gigabytes
  // before Create() refused it.
  if (int64_t{cells} * m > Automaton::kMaxSize) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_states * num_actions * layers must be <= %d, got %d * %d * 1",
        Automaton::kMaxSize, cells, m));
  }
  std::vector<bool> blocked(cells, false);
  for (size_t i = 0; i < spec.obstacles.size(); ++i) {
    const Cell c = spec.obstacles[i];
    if (absl::Status s =
            CheckCell(spec, c, absl::StrFormat("obstacles[%d]", i));
        !s.ok()) {
      return s;
    }
    blocked[GridState(spec, c)] = true;
  }
  if (absl::Status s = CheckCell(spec, spec.start, "start"); !s.ok()) return s;
  if (blocked[GridState(spec, spec.start)]) {
    return absl::InvalidArgumentError(
        absl::StrFormat("start must not be an obstacle, got (%d,%d)",
                        spec.start.x, spec.start.y));
  }
  if (spec.goals.empty()) {
    return absl::InvalidArgumentError("goals must not be empty");
  }
  for (size_t i = 0; i < spec.goals.size(); ++i) {
    const Cell c = spec.goals[i];
    const std::string field = absl::StrFormat("goals[%d]", i);
    if (absl::Status s = CheckCell(spec, c, field); !s.ok()) return s;
    if (blocked[GridState(spec, c)]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s must not be an obstacle, got (%d,%d)", field, c.x, c.y));
    }
  }
  return blocked;
}

Cell GridMoveTarget(const GridSpec& spec, const std::vector<bool>& blocked,
                    Cell c, GridMove move) {
  const Cell to{c.x + move.dx, c.y + move.dy};
  if (!IsFree(spec, blocked, to)) return c;
  // A diagonal passes both orthogonal neighbours: it may not cut a corner.
  if (move.dx != 0 && move.dy != 0 &&
      (!IsFree(spec, blocked, Cell{c.x + move.dx, c.y}) ||
       !IsFree(spec, blocked, Cell{c.x, c.y + move.dy}))) {
    return c;
  }
  return to;
}

absl::StatusOr<Automaton> MakeGridWorld(const GridSpec& spec) {
  // Before the room's checks, as Automaton::Create() would, but before any
  // table is filled.
  if (spec.horizon < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("horizon must be >= 0, got %d", spec.horizon));
  }
  absl::StatusOr<std::vector<bool>> blocked = GridBlockedCells(spec);
  if (!blocked.ok()) return blocked.status();
  const int cells = spec.width * spec.height;
  const std::vector<GridMove> moves = GridMoves(spec.actions);
  const int m = static_cast<int>(moves.size());
  std::vector<bool> goal(cells, false);
  for (const Cell c : spec.goals) goal[GridState(spec, c)] = true;
  AutomatonSpec out;
  out.num_states = cells;
  out.horizon = spec.horizon;
  out.start_state = static_cast<int>(GridState(spec, spec.start));
  for (const GridMove& move : moves) out.action_names.push_back(move.name);
  out.next.assign(1, std::vector<int64_t>(static_cast<size_t>(cells) * m));
  out.reward.assign(1, std::vector<double>(static_cast<size_t>(cells) * m));
  for (int s = 0; s < cells; ++s) {
    const Cell c = GridCell(spec, s);
    for (int a = 0; a < m; ++a) {
      const StateId next =
          GridState(spec, GridMoveTarget(spec, *blocked, c, moves[a]));
      out.next[0][static_cast<size_t>(s) * m + a] = next;
      out.reward[0][static_cast<size_t>(s) * m + a] = goal[next] ? 1.0 : 0.0;
    }
  }
  return Automaton::Create(std::move(out));
}

}  // namespace kplan
