#include "core/automaton/grid_world.h"

#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "core/util/quote.h"

namespace kplan {
namespace {

struct Move {
  const char* name;
  int dx;
  int dy;
};

constexpr Move kRight{"right", 1, 0};
constexpr Move kDown{"down", 0, 1};
constexpr Move kLeft{"left", -1, 0};
constexpr Move kUp{"up", 0, -1};
constexpr Move kStay{"stay", 0, 0};
constexpr Move kDownRight{"down-right", 1, 1};
constexpr Move kDownLeft{"down-left", -1, 1};
constexpr Move kUpLeft{"up-left", -1, -1};
constexpr Move kUpRight{"up-right", 1, -1};

std::vector<Move> MovesOf(GridActions actions) {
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

absl::Status CheckCell(const GridSpec& spec, Cell c, const std::string& field) {
  if (c.x < 1 || c.x > spec.width || c.y < 1 || c.y > spec.height) {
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

int GridActionCount(GridActions actions) {
  return static_cast<int>(MovesOf(actions).size());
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

absl::StatusOr<Automaton> MakeGridWorld(const GridSpec& spec) {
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
  const std::vector<Move> moves = MovesOf(spec.actions);
  const int m = static_cast<int>(moves.size());
  // Automaton::Create() refuses a negative horizon and |S| * |A| * (T + 1) >
  // kMaxSize, but only after this function has filled the |S| * |A| tables:
  // refuse first, or a large room allocates gigabytes before the error.
  if (spec.horizon < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("horizon must be >= 0, got %d", spec.horizon));
  }
  if (int64_t{cells} * m > Automaton::kMaxSize / (int64_t{spec.horizon} + 1)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "num_states * num_actions * (horizon + 1) must be <= %d, got %d * %d "
        "* %d",
        Automaton::kMaxSize, cells, m, int64_t{spec.horizon} + 1));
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
  std::vector<bool> goal(cells, false);
  for (size_t i = 0; i < spec.goals.size(); ++i) {
    const Cell c = spec.goals[i];
    const std::string field = absl::StrFormat("goals[%d]", i);
    if (absl::Status s = CheckCell(spec, c, field); !s.ok()) return s;
    if (blocked[GridState(spec, c)]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s must not be an obstacle, got (%d,%d)", field, c.x, c.y));
    }
    goal[GridState(spec, c)] = true;
  }
  AutomatonSpec out;
  out.num_states = cells;
  out.horizon = spec.horizon;
  out.start_state = static_cast<int>(GridState(spec, spec.start));
  for (const Move& move : moves) out.action_names.push_back(move.name);
  out.next.assign(1, std::vector<int64_t>(static_cast<size_t>(cells) * m));
  out.reward.assign(1, std::vector<double>(static_cast<size_t>(cells) * m));
  for (int s = 0; s < cells; ++s) {
    const Cell c = GridCell(spec, s);
    for (int a = 0; a < m; ++a) {
      Cell to{c.x + moves[a].dx, c.y + moves[a].dy};
      if (to.x < 1 || to.x > spec.width || to.y < 1 || to.y > spec.height ||
          blocked[GridState(spec, to)]) {
        to = c;
      }
      const StateId next = GridState(spec, to);
      out.next[0][s * m + a] = next;
      out.reward[0][s * m + a] = goal[next] ? 1.0 : 0.0;
    }
  }
  return Automaton::Create(std::move(out));
}

}  // namespace kplan
