#include "client/request_flags.h"

#include <cstdint>
#include <optional>

#include "absl/flags/flag.h"
#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "client/command_line.h"
#include "core/util/read_file.h"
#include "google/protobuf/util/json_util.h"

ABSL_FLAG(std::string, estimator, "",
          "complexity, cops, plan, scap, loadtest: bdm or lz76 (default bdm)");
ABSL_FLAG(std::string, table, "",
          "complexity, cops, plan, scap, loadtest: CTM table name (see kplan "
          "tables)");
ABSL_FLAG(std::string, partition, "",
          "ignore, recursive or correlated (default recursive)");
ABSL_FLAG(std::optional<int>, block, std::nullopt,
          "Block length >= 1 (default: 12 or the table's max)");
ABSL_FLAG(std::optional<int>, min_length, std::nullopt,
          "recursive: shortest tail kept, >= 1 (default 2)");
ABSL_FLAG(std::optional<int>, shift, std::nullopt,
          "correlated: distance between blocks, >= 1 (default 1)");

ABSL_FLAG(std::string, spec, "",
          "solve, cops, plan, scap, loadtest: JSON file with the request "
          "message (protobuf JSON mapping); flags override its fields");
ABSL_FLAG(std::string, preset, "",
          "Grid world (solve, cops, plan, scap, loadtest): eval1, "
          "eval2-corner or eval2-center");
ABSL_FLAG(std::optional<int>, grid, std::nullopt, "An N x N room, N >= 1");
ABSL_FLAG(std::optional<int>, width, std::nullopt,
          "Room width >= 1 (instead of --grid)");
ABSL_FLAG(std::optional<int>, height, std::nullopt,
          "Room height >= 1 (instead of --grid)");
ABSL_FLAG(std::optional<int>, actions, std::nullopt,
          "Robot actions: 4, 5, 8 or 9 (default 5)");
ABSL_FLAG(std::string, goal, "",
          "corner, center (placed by the server in the room it builds) or "
          "X,Y (1-based)");
ABSL_FLAG(std::string, start, "", "Start cell X,Y of the room (default 1,1)");
ABSL_FLAG(std::string, obstacles, "", "Obstacle cells: X,Y;X,Y;...");
ABSL_FLAG(std::optional<int>, horizon, std::nullopt,
          "Horizon T >= 0 (actions a_0..a_T); default for a room without a "
          "preset (a --map too): the shortest path's moves - 1");
ABSL_FLAG(std::string, map, "",
          "A MovingAI .map file: the room's size and blocked cells (with "
          "--start X,Y and --goal X,Y, 1-based, x = column, y = row)");

ABSL_FLAG(std::optional<int64_t>, k, std::nullopt,
          "cops, plan, loadtest: sequences to find, >= 1 (default 30)");
ABSL_FLAG(std::optional<int64_t>, max_nodes, std::nullopt,
          "cops, plan, scap, loadtest: node expansion budget >= 1 (default: "
          "server cap)");
ABSL_FLAG(std::optional<int64_t>, max_memory_bytes, std::nullopt,
          "cops, plan, scap, loadtest: search memory budget in bytes, >= 1 "
          "(default: server cap)");

namespace kplan::client {
namespace {

// Sets `*out` from an optional int flag that must be >= min.
template <typename T, typename Setter>
absl::Status SetIfGiven(const absl::Flag<std::optional<T>>& flag, T min,
                        Setter set) {
  absl::StatusOr<std::optional<T>> value = FlagAtLeast(flag, min);
  if (!value.ok()) return value.status();
  if (value->has_value()) set(**value);
  return absl::OkStatus();
}

}  // namespace

absl::Status ApplyEstimatorFlags(v1::Estimator* e) {
  const std::string kind = absl::GetFlag(FLAGS_estimator);
  if (kind == "bdm") {
    e->set_kind(v1::ESTIMATOR_KIND_BDM);
  } else if (kind == "lz76") {
    e->set_kind(v1::ESTIMATOR_KIND_LZ76);
  } else if (!kind.empty()) {
    return FlagError("estimator", "bdm or lz76");
  }
  if (!absl::GetFlag(FLAGS_table).empty()) {
    e->set_table(absl::GetFlag(FLAGS_table));
  }
  const std::string partition = absl::GetFlag(FLAGS_partition);
  if (partition == "ignore") {
    e->set_partition(v1::PARTITION_IGNORE);
  } else if (partition == "recursive") {
    e->set_partition(v1::PARTITION_RECURSIVE);
  } else if (partition == "correlated") {
    e->set_partition(v1::PARTITION_CORRELATED);
  } else if (!partition.empty()) {
    return FlagError("partition", "ignore, recursive or correlated");
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_block, 1, [e](int v) { e->set_block(v); });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_min_length, 1, [e](int v) { e->set_min_length(v); });
      !s.ok()) {
    return s;
  }
  return SetIfGiven(FLAGS_shift, 1, [e](int v) { e->set_shift(v); });
}

absl::Status ParseCell(absl::string_view flag, absl::string_view text,
                       v1::Cell* cell) {
  std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  int x, y;
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &x) ||
      !absl::SimpleAtoi(parts[1], &y)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, " takes cells X,Y (1-based), got \"",
                     absl::CHexEscape(text), "\""));
  }
  cell->set_x(x);
  cell->set_y(y);
  return absl::OkStatus();
}

absl::StatusOr<std::vector<v1::Cell>> ParseCells(absl::string_view flag,
                                                 absl::string_view text) {
  std::vector<v1::Cell> cells;
  for (absl::string_view part : absl::StrSplit(text, ';', absl::SkipEmpty())) {
    if (absl::Status s = ParseCell(flag, part, &cells.emplace_back());
        !s.ok()) {
      return s;
    }
  }
  if (cells.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, " takes cells X,Y;X,Y;... (1-based), got \"",
                     absl::CHexEscape(text), "\""));
  }
  return cells;
}

absl::Status ApplyGridFlags(v1::Automaton* automaton) {
  const std::string preset = absl::GetFlag(FLAGS_preset);
  const bool any = !preset.empty() || absl::GetFlag(FLAGS_grid).has_value() ||
                   absl::GetFlag(FLAGS_width).has_value() ||
                   absl::GetFlag(FLAGS_height).has_value() ||
                   absl::GetFlag(FLAGS_actions).has_value() ||
                   !absl::GetFlag(FLAGS_goal).empty() ||
                   !absl::GetFlag(FLAGS_start).empty() ||
                   !absl::GetFlag(FLAGS_obstacles).empty() ||
                   !absl::GetFlag(FLAGS_map).empty() ||
                   absl::GetFlag(FLAGS_horizon).has_value();
  if (!any) return absl::OkStatus();
  v1::GridWorld* grid = automaton->mutable_grid();
  if (preset == "eval1") {
    grid->set_preset(v1::GRID_PRESET_EVAL1);
  } else if (preset == "eval2-corner") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CORNER);
  } else if (preset == "eval2-center") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CENTER);
  } else if (!preset.empty()) {
    return FlagError("preset", "eval1, eval2-corner or eval2-center");
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_grid, 1, [grid](int v) { grid->set_size(v); });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_width, 1, [grid](int v) { grid->set_width(v); });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_height, 1, [grid](int v) { grid->set_height(v); });
      !s.ok()) {
    return s;
  }
  if (const std::optional<int> actions = absl::GetFlag(FLAGS_actions)) {
    switch (*actions) {
      case 4:
        grid->set_actions(v1::GRID_ACTION_SET_FOUR);
        break;
      case 5:
        grid->set_actions(v1::GRID_ACTION_SET_FIVE);
        break;
      case 8:
        grid->set_actions(v1::GRID_ACTION_SET_EIGHT);
        break;
      case 9:
        grid->set_actions(v1::GRID_ACTION_SET_NINE);
        break;
      default:
        return FlagError("actions", "4, 5, 8 or 9");
    }
  }
  const std::string goal = absl::GetFlag(FLAGS_goal);
  if (goal == "corner" || goal == "center") {
    // The server places it in the room as built (a preset's size, too).
    grid->clear_goals();
    grid->set_goal_position(goal == "corner" ? v1::GRID_GOAL_POSITION_CORNER
                                             : v1::GRID_GOAL_POSITION_CENTER);
  } else if (!goal.empty()) {
    grid->clear_goals();
    grid->clear_goal_position();
    if (absl::Status s = ParseCell("goal", goal, grid->add_goals()); !s.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(s.message(), "; or corner or center"));
    }
  }
  if (!absl::GetFlag(FLAGS_start).empty()) {
    if (absl::Status s = ParseCell("start", absl::GetFlag(FLAGS_start),
                                   grid->mutable_start());
        !s.ok()) {
      return s;
    }
  }
  if (const std::string path = absl::GetFlag(FLAGS_map); !path.empty()) {
    absl::StatusOr<std::string> text = ReadMapFile(path);
    if (!text.ok()) return text.status();
    grid->set_map(*std::move(text));
  }
  if (!absl::GetFlag(FLAGS_obstacles).empty()) {
    absl::StatusOr<std::vector<v1::Cell>> cells =
        ParseCells("obstacles", absl::GetFlag(FLAGS_obstacles));
    if (!cells.ok()) return cells.status();
    grid->clear_obstacles();
    for (const v1::Cell& c : *cells) *grid->add_obstacles() = c;
  }
  return SetIfGiven(FLAGS_horizon, 0, [grid](int v) { grid->set_horizon(v); });
}

absl::StatusOr<std::string> ReadMapFile(const std::string& path) {
  return ReadFileBounded(path, kMaxInputFileBytes, "--map");
}

absl::Status ApplyBudgetFlags(v1::SearchBudget* budget) {
  if (absl::Status s =
          SetIfGiven(FLAGS_k, int64_t{1},
                     [budget](int64_t v) { budget->set_max_results(v); });
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          SetIfGiven(FLAGS_max_nodes, int64_t{1},
                     [budget](int64_t v) { budget->set_max_nodes(v); });
      !s.ok()) {
    return s;
  }
  return SetIfGiven(FLAGS_max_memory_bytes, int64_t{1},
                    [budget](int64_t v) { budget->set_max_memory_bytes(v); });
}

absl::Status LoadSpec(google::protobuf::Message* request) {
  const std::string path = absl::GetFlag(FLAGS_spec);
  if (path.empty()) return absl::OkStatus();
  absl::StatusOr<std::string> text =
      ReadFileBounded(path, kMaxInputFileBytes, "--spec");
  if (!text.ok()) return text.status();
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  auto status =
      google::protobuf::util::JsonStringToMessage(*text, request, options);
  if (!status.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--spec ", path, ": ", status.ToString()));
  }
  return absl::OkStatus();
}

}  // namespace kplan::client
