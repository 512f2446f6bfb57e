#include "client/request_flags.h"

#include <fstream>
#include <sstream>

#include "absl/flags/flag.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "google/protobuf/util/json_util.h"

ABSL_FLAG(std::string, estimator, "", "bdm or lz76 (default bdm)");
ABSL_FLAG(std::string, table, "", "CTM table name (see kplan tables)");
ABSL_FLAG(std::string, partition, "",
          "ignore, recursive or correlated (default recursive)");
ABSL_FLAG(int, block, -1, "Block length (default: 12 or the table's max)");
ABSL_FLAG(int, min_length, -1, "recursive: shortest tail kept (default 2)");
ABSL_FLAG(int, shift, -1, "correlated: distance between blocks (default 1)");

ABSL_FLAG(std::string, spec, "",
          "JSON file with the request message (protobuf JSON mapping); "
          "flags override its fields");
ABSL_FLAG(std::string, preset, "", "eval1, eval2-corner or eval2-center");
ABSL_FLAG(int, grid, 0, "An N x N room");
ABSL_FLAG(int, width, 0, "Room width (instead of --grid)");
ABSL_FLAG(int, height, 0, "Room height (instead of --grid)");
ABSL_FLAG(int, actions, 0, "Robot actions: 4, 5, 8 or 9 (default 5)");
ABSL_FLAG(std::string, goal, "", "corner, center or X,Y (1-based)");
ABSL_FLAG(std::string, start, "", "Start cell X,Y (default 1,1)");
ABSL_FLAG(std::string, obstacles, "", "Obstacle cells: X,Y;X,Y;...");
ABSL_FLAG(int, horizon, -1, "Horizon T (actions a_0..a_T)");

ABSL_FLAG(int64_t, k, 0, "Sequences to find (default 30)");
ABSL_FLAG(int64_t, max_nodes, 0, "Node expansion budget (default: server cap)");
ABSL_FLAG(int64_t, max_memory_bytes, 0,
          "Search memory budget (default: server cap)");

namespace kplan::client {

absl::Status ApplyEstimatorFlags(v1::Estimator* e) {
  const std::string kind = absl::GetFlag(FLAGS_estimator);
  if (kind == "bdm") {
    e->set_kind(v1::ESTIMATOR_KIND_BDM);
  } else if (kind == "lz76") {
    e->set_kind(v1::ESTIMATOR_KIND_LZ76);
  } else if (!kind.empty()) {
    return absl::InvalidArgumentError("--estimator must be bdm or lz76, got " +
                                      kind);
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
    return absl::InvalidArgumentError(
        "--partition must be ignore, recursive or correlated, got " +
        partition);
  }
  // -1 means "not given": the spec's value or the server's default stays.
  if (absl::GetFlag(FLAGS_block) != -1)
    e->set_block(absl::GetFlag(FLAGS_block));
  if (absl::GetFlag(FLAGS_min_length) != -1) {
    e->set_min_length(absl::GetFlag(FLAGS_min_length));
  }
  if (absl::GetFlag(FLAGS_shift) != -1)
    e->set_shift(absl::GetFlag(FLAGS_shift));
  return absl::OkStatus();
}

absl::Status ParseCell(const std::string& text, v1::Cell* cell) {
  std::vector<std::string> parts = absl::StrSplit(text, ',');
  int x, y;
  if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &x) ||
      !absl::SimpleAtoi(parts[1], &y)) {
    return absl::InvalidArgumentError(
        absl::StrCat("a cell is X,Y (1-based), got \"", text, "\""));
  }
  cell->set_x(x);
  cell->set_y(y);
  return absl::OkStatus();
}

absl::Status ApplyGridFlags(v1::Automaton* automaton) {
  const std::string preset = absl::GetFlag(FLAGS_preset);
  const bool any =
      !preset.empty() || absl::GetFlag(FLAGS_grid) > 0 ||
      absl::GetFlag(FLAGS_width) > 0 || absl::GetFlag(FLAGS_height) > 0 ||
      absl::GetFlag(FLAGS_actions) > 0 || !absl::GetFlag(FLAGS_goal).empty() ||
      !absl::GetFlag(FLAGS_start).empty() ||
      !absl::GetFlag(FLAGS_obstacles).empty() ||
      absl::GetFlag(FLAGS_horizon) >= 0;
  if (!any) return absl::OkStatus();
  v1::GridWorld* grid = automaton->mutable_grid();
  if (preset == "eval1") {
    grid->set_preset(v1::GRID_PRESET_EVAL1);
  } else if (preset == "eval2-corner") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CORNER);
  } else if (preset == "eval2-center") {
    grid->set_preset(v1::GRID_PRESET_EVAL2_CENTER);
  } else if (!preset.empty()) {
    return absl::InvalidArgumentError(
        "--preset must be eval1, eval2-corner or eval2-center, got " + preset);
  }
  if (absl::GetFlag(FLAGS_grid) > 0) grid->set_size(absl::GetFlag(FLAGS_grid));
  if (absl::GetFlag(FLAGS_width) > 0)
    grid->set_width(absl::GetFlag(FLAGS_width));
  if (absl::GetFlag(FLAGS_height) > 0) {
    grid->set_height(absl::GetFlag(FLAGS_height));
  }
  switch (absl::GetFlag(FLAGS_actions)) {
    case 0:
      break;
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
      return absl::InvalidArgumentError(
          absl::StrCat("--actions must be 4, 5, 8 or 9, got ",
                       absl::GetFlag(FLAGS_actions)));
  }
  // Room size as the server will see it, for --goal corner|center.
  const int width = grid->has_width()  ? grid->width()
                    : grid->has_size() ? grid->size()
                    : grid->preset() == v1::GRID_PRESET_UNSPECIFIED ? 0
                                                                    : 60;
  const int height = grid->has_height() ? grid->height()
                     : grid->has_size() ? grid->size()
                                        : width;
  const std::string goal = absl::GetFlag(FLAGS_goal);
  if (!goal.empty()) {
    grid->clear_goals();
    v1::Cell* cell = grid->add_goals();
    if (goal == "corner" || goal == "center") {
      if (width == 0) {
        return absl::InvalidArgumentError(
            "--goal corner|center needs --grid, --width/--height or --preset");
      }
      cell->set_x(goal == "corner" ? width : (width + 1) / 2);
      cell->set_y(goal == "corner" ? height : (height + 1) / 2);
    } else if (absl::Status s = ParseCell(goal, cell); !s.ok()) {
      return s;
    }
  }
  if (!absl::GetFlag(FLAGS_start).empty()) {
    if (absl::Status s =
            ParseCell(absl::GetFlag(FLAGS_start), grid->mutable_start());
        !s.ok()) {
      return s;
    }
  }
  if (!absl::GetFlag(FLAGS_obstacles).empty()) {
    for (absl::string_view part : absl::StrSplit(absl::GetFlag(FLAGS_obstacles),
                                                 ';', absl::SkipEmpty())) {
      if (absl::Status s = ParseCell(std::string(part), grid->add_obstacles());
          !s.ok()) {
        return s;
      }
    }
  }
  if (absl::GetFlag(FLAGS_horizon) >= 0) {
    grid->set_horizon(absl::GetFlag(FLAGS_horizon));
  }
  return absl::OkStatus();
}

void ApplyBudgetFlags(v1::SearchBudget* budget) {
  if (absl::GetFlag(FLAGS_k) != 0)
    budget->set_max_results(absl::GetFlag(FLAGS_k));
  if (absl::GetFlag(FLAGS_max_nodes) != 0) {
    budget->set_max_nodes(absl::GetFlag(FLAGS_max_nodes));
  }
  if (absl::GetFlag(FLAGS_max_memory_bytes) != 0) {
    budget->set_max_memory_bytes(absl::GetFlag(FLAGS_max_memory_bytes));
  }
}

absl::Status LoadSpec(google::protobuf::Message* request) {
  const std::string path = absl::GetFlag(FLAGS_spec);
  if (path.empty()) return absl::OkStatus();
  std::ifstream in(path);
  if (!in) return absl::NotFoundError("cannot open --spec " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  auto status =
      google::protobuf::util::JsonStringToMessage(ss.str(), request, options);
  if (!status.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--spec ", path, ": ", status.ToString()));
  }
  return absl::OkStatus();
}

}  // namespace kplan::client
