#include "client/request_flags.h"

#include <cstdint>
#include <optional>

#include "absl/strings/escaping.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "core/util/read_file.h"
#include "google/protobuf/util/json_util.h"

namespace kplan::client {

void AddEstimatorFlags(Command& command, EstimatorFlags* flags) {
  command.Group("Estimator");
  command.Choice("estimator", &flags->estimator, {"bdm", "lz76"}, "bdm or lz76",
                 "bdm or lz76 (default bdm)");
  command.Text("table", &flags->table, "CTM table name (see kplan tables)");
  command.Choice("partition", &flags->partition,
                 {"ignore", "recursive", "correlated"},
                 "ignore, recursive or correlated",
                 "How BDM splits a sequence into blocks (default recursive)");
  command.Integer("block", &flags->block, 1,
                  "Block length (default: 12 or the table's max)");
  command.Integer("min_length", &flags->min_length, 1,
                  "recursive: shortest tail kept (default 2)");
  command.Integer("shift", &flags->shift, 1,
                  "correlated: distance between blocks (default 1)");
}

void ApplyEstimatorFlags(const EstimatorFlags& flags, v1::Estimator* e) {
  if (flags.estimator == "bdm") e->set_kind(v1::ESTIMATOR_KIND_BDM);
  if (flags.estimator == "lz76") e->set_kind(v1::ESTIMATOR_KIND_LZ76);
  if (!flags.table.empty()) e->set_table(flags.table);
  if (flags.partition == "ignore") e->set_partition(v1::PARTITION_IGNORE);
  if (flags.partition == "recursive") {
    e->set_partition(v1::PARTITION_RECURSIVE);
  }
  if (flags.partition == "correlated") {
    e->set_partition(v1::PARTITION_CORRELATED);
  }
  if (flags.block) e->set_block(*flags.block);
  if (flags.min_length) e->set_min_length(*flags.min_length);
  if (flags.shift) e->set_shift(*flags.shift);
}

void AddAutomatonFlags(Command& command, AutomatonFlags* flags) {
  command.Group("Automaton");
  command.Text("spec", &flags->spec,
               "JSON file with the request message (protobuf JSON mapping); "
               "flags override its fields");
  command.Choice("preset", &flags->preset,
                 {"eval1", "eval2-corner", "eval2-center"},
                 "eval1, eval2-corner or eval2-center",
                 "Grid world preset of the paper's evaluation");
  command.Integer("grid", &flags->grid, 1, "An N x N room");
  command.Integer("width", &flags->width, 1, "Room width (instead of --grid)");
  command.Integer("height", &flags->height, 1,
                  "Room height (instead of --grid)");
  command.Choice("actions", &flags->actions, {"4", "5", "8", "9"},
                 "4, 5, 8 or 9", "Robot actions: 4, 5, 8 or 9 (default 5)");
  command.Text("goal", &flags->goal,
               "corner, center (placed by the server in the room it builds) "
               "or X,Y (1-based)");
  command.Text("start", &flags->start,
               "Start cell X,Y of the room (default 1,1)");
  command.Text("obstacles", &flags->obstacles, "Obstacle cells: X,Y;X,Y;...");
  command.Integer("horizon", &flags->horizon, 0,
                  "Horizon T (actions a_0..a_T); default for a room without "
                  "a preset (a --map too): the shortest path's moves - 1");
  command.Text("map", &flags->map,
               "A MovingAI .map file: the room's size and blocked cells (with "
               "--start X,Y and --goal X,Y, 1-based, x = column, y = row)");
}

void AddBudgetFlags(Command& command, BudgetFlags* flags, bool with_k) {
  command.Group("Search budget");
  if (with_k) {
    command.Integer("k", &flags->k, 1, "Sequences to find (default 30)");
  }
  command.Integer("max_nodes", &flags->max_nodes, 1,
                  "Node expansion budget (default: the server's cap)");
  command.Integer("max_memory_bytes", &flags->max_memory_bytes, 1,
                  "Search memory budget in bytes (default: the server's cap)");
}

void AddCopsModeFlag(Command& command, std::string* mode) {
  command.Choice("mode", mode, {"paper", "exact"}, "paper or exact",
                 "COPS mode: paper or exact (default: the spec's mode, else "
                 "paper)");
}

void ApplyCopsModeFlag(const std::string& mode, v1::CopsRequest* request) {
  if (mode == "exact") request->set_mode(v1::COPS_MODE_EXACT);
  if (mode == "paper" || request->mode() == v1::COPS_MODE_UNSPECIFIED) {
    request->set_mode(v1::COPS_MODE_PAPER);
  }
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

absl::Status ApplyGridFlags(const AutomatonFlags& flags,
                            v1::Automaton* automaton) {
  const bool any =
      !flags.preset.empty() || flags.grid || flags.width || flags.height ||
      !flags.actions.empty() || !flags.goal.empty() || !flags.start.empty() ||
      !flags.obstacles.empty() || !flags.map.empty() || flags.horizon;
  if (!any) return absl::OkStatus();
  v1::GridWorld* grid = automaton->mutable_grid();
  if (flags.preset == "eval1") grid->set_preset(v1::GRID_PRESET_EVAL1);
  if (flags.preset == "eval2-corner") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CORNER);
  }
  if (flags.preset == "eval2-center") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CENTER);
  }
  if (flags.grid) grid->set_size(*flags.grid);
  if (flags.width) grid->set_width(*flags.width);
  if (flags.height) grid->set_height(*flags.height);
  if (flags.actions == "4") grid->set_actions(v1::GRID_ACTION_SET_FOUR);
  if (flags.actions == "5") grid->set_actions(v1::GRID_ACTION_SET_FIVE);
  if (flags.actions == "8") grid->set_actions(v1::GRID_ACTION_SET_EIGHT);
  if (flags.actions == "9") grid->set_actions(v1::GRID_ACTION_SET_NINE);
  if (flags.goal == "corner" || flags.goal == "center") {
    // The server places it in the room as built (a preset's size, too).
    grid->clear_goals();
    grid->set_goal_position(flags.goal == "corner"
                                ? v1::GRID_GOAL_POSITION_CORNER
                                : v1::GRID_GOAL_POSITION_CENTER);
  } else if (!flags.goal.empty()) {
    grid->clear_goals();
    grid->clear_goal_position();
    if (absl::Status s = ParseCell("goal", flags.goal, grid->add_goals());
        !s.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat(s.message(), "; or corner or center"));
    }
  }
  if (!flags.start.empty()) {
    if (absl::Status s = ParseCell("start", flags.start, grid->mutable_start());
        !s.ok()) {
      return s;
    }
  }
  if (!flags.map.empty()) {
    absl::StatusOr<std::string> text = ReadMapFile(flags.map);
    if (!text.ok()) return text.status();
    grid->set_map(*std::move(text));
  }
  if (!flags.obstacles.empty()) {
    absl::StatusOr<std::vector<v1::Cell>> cells =
        ParseCells("obstacles", flags.obstacles);
    if (!cells.ok()) return cells.status();
    grid->clear_obstacles();
    for (const v1::Cell& c : *cells) *grid->add_obstacles() = c;
  }
  if (flags.horizon) grid->set_horizon(*flags.horizon);
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadMapFile(const std::string& path) {
  return ReadFileBounded(path, kMaxInputFileBytes, "--map");
}

void ApplyBudgetFlags(const BudgetFlags& flags, v1::SearchBudget* budget) {
  if (flags.k) budget->set_max_results(*flags.k);
  if (flags.max_nodes) budget->set_max_nodes(*flags.max_nodes);
  if (flags.max_memory_bytes) {
    budget->set_max_memory_bytes(*flags.max_memory_bytes);
  }
}

absl::Status LoadSpec(const AutomatonFlags& flags,
                      google::protobuf::Message* request) {
  const std::string& path = flags.spec;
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
