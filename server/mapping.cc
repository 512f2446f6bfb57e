#include "server/mapping.h"

#include <algorithm>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "absl/time/time.h"
#include "core/complexity/symbols.h"
#include "core/requests/grid_request.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"

namespace kplan::server {
namespace {

using ::kplan::server::ToProto;  // the cell's (mapping.h)

// REQUIRES: CheckEnum(set) is OK.
GridActions ToCore(v1::GridActionSet set) {
  switch (set) {
    case v1::GRID_ACTION_SET_FOUR:
      return GridActions::kFour;
    case v1::GRID_ACTION_SET_EIGHT:
      return GridActions::kEight;
    case v1::GRID_ACTION_SET_NINE:
      return GridActions::kNine;
    case v1::GRID_ACTION_SET_UNSPECIFIED:
    case v1::GRID_ACTION_SET_FIVE:
    default:  // the generated sentinels
      return GridActions::kFive;
  }
}

GridPreset ToCore(v1::GridPreset preset) {
  switch (preset) {
    case v1::GRID_PRESET_EVAL1:
      return GridPreset::kEval1;
    case v1::GRID_PRESET_EVAL2_CORNER:
      return GridPreset::kEval2Corner;
    case v1::GRID_PRESET_EVAL2_CENTER:
      return GridPreset::kEval2Center;
    case v1::GRID_PRESET_UNSPECIFIED:
    default:  // the generated sentinels; CheckEnum refused them
      return GridPreset::kNone;
  }
}

GridGoalPosition ToCore(v1::GridGoalPosition position) {
  switch (position) {
    case v1::GRID_GOAL_POSITION_CORNER:
      return GridGoalPosition::kCorner;
    case v1::GRID_GOAL_POSITION_CENTER:
      return GridGoalPosition::kCenter;
    case v1::GRID_GOAL_POSITION_UNSPECIFIED:
    default:  // the generated sentinels; CheckEnum refused them
      return GridGoalPosition::kAsGiven;
  }
}

// REQUIRES: CheckEnum(p) is OK.
Partition ToCore(v1::Partition p) {
  switch (p) {
    case v1::PARTITION_IGNORE:
      return Partition::kIgnore;
    case v1::PARTITION_CORRELATED:
      return Partition::kCorrelated;
    case v1::PARTITION_UNSPECIFIED:
    case v1::PARTITION_RECURSIVE:
    default:  // the generated sentinels; CheckEnum refused them
      return Partition::kRecursive;
  }
}

v1::Partition ToProto(Partition p) {
  switch (p) {
    case Partition::kIgnore:
      return v1::PARTITION_IGNORE;
    case Partition::kRecursive:
      return v1::PARTITION_RECURSIVE;
    case Partition::kCorrelated:
      return v1::PARTITION_CORRELATED;
  }
  return v1::PARTITION_UNSPECIFIED;
}

absl::StatusOr<ResolvedAutomaton> ResolveInline(
    const v1::InlineAutomaton& proto, int64_t max_automaton_size,
    BuildReservation reserve) {
  if (absl::Status s = CheckStoredSize(
          proto.num_states(), proto.action_names_size(), proto.next_size(),
          max_automaton_size, "automaton.inline");
      !s.ok()) {
    return s;
  }
  // The message holds the tables already; the spec and the automaton copy
  // them once each.
  if (absl::Status s =
          reserve(2 * AutomatonTableBytes(std::max(proto.num_states(), 0),
                                          proto.action_names_size(),
                                          proto.next_size()));
      !s.ok()) {
    return s;
  }
  AutomatonSpec spec;
  spec.num_states = proto.num_states();
  spec.action_names.assign(proto.action_names().begin(),
                           proto.action_names().end());
  spec.horizon = proto.horizon();
  spec.start_state = proto.start_state();
  for (const v1::NextLayer& layer : proto.next()) {
    spec.next.emplace_back(layer.states().begin(), layer.states().end());
  }
  for (const v1::RewardLayer& layer : proto.reward()) {
    spec.reward.emplace_back(layer.values().begin(), layer.values().end());
  }
  absl::StatusOr<Automaton> automaton = Automaton::Create(std::move(spec));
  if (!automaton.ok()) {
    return absl::Status(
        automaton.status().code(),
        absl::StrCat("automaton.inline.", automaton.status().message()));
  }
  ResolvedAutomaton out;
  out.automaton = std::make_shared<const Automaton>(*std::move(automaton));
  return out;
}

using ::kplan::server::ToCore;  // the cells' (mapping.h)
Cell ToCore(const v1::Cell& cell) { return Cell{cell.x(), cell.y()}; }

// The plain request a GridWorld message is (enum values checked). The map
// is not copied: the request points into `proto`.
absl::StatusOr<GridRequest> ToGridRequest(const v1::GridWorld& proto) {
  if (absl::Status s = CheckEnum(proto.preset(), "automaton.grid.preset");
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckEnum(proto.actions(), "automaton.grid.actions");
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckEnum(proto.goal_position(), "automaton.grid.goal_position");
      !s.ok()) {
    return s;
  }
  GridRequest out;
  out.preset = ToCore(proto.preset());
  if (proto.has_size()) out.size = proto.size();
  if (proto.has_width()) out.width = proto.width();
  if (proto.has_height()) out.height = proto.height();
  out.actions = ToCore(proto.actions());
  if (proto.has_start()) out.start = ToCore(proto.start());
  out.goals = ToCore(proto.goals());
  out.goal_position = ToCore(proto.goal_position());
  out.obstacles = ToCore(proto.obstacles());
  if (proto.has_horizon()) out.horizon = proto.horizon();
  out.map = proto.map();
  return out;
}

absl::StatusOr<ResolvedAutomaton> ResolveGrid(const v1::GridWorld& proto,
                                              int64_t max_automaton_size,
                                              BuildReservation reserve) {
  absl::StatusOr<GridRequest> request = ToGridRequest(proto);
  if (!request.ok()) return request.status();
  absl::StatusOr<BuiltGrid> built =
      BuildGrid(*request, max_automaton_size, reserve);
  if (!built.ok()) return built.status();
  ResolvedAutomaton out;
  out.automaton = std::move(built->automaton);
  out.grid = std::move(built->spec);
  if (!proto.map().empty()) {
    out.map = std::make_shared<const std::string>(proto.map());
  }
  return out;
}

v1::GridWorld ToProto(const GridSpec& spec) {
  v1::GridWorld out;
  out.set_width(spec.width);
  out.set_height(spec.height);
  switch (spec.actions) {
    case GridActions::kFour:
      out.set_actions(v1::GRID_ACTION_SET_FOUR);
      break;
    case GridActions::kFive:
      out.set_actions(v1::GRID_ACTION_SET_FIVE);
      break;
    case GridActions::kEight:
      out.set_actions(v1::GRID_ACTION_SET_EIGHT);
      break;
    case GridActions::kNine:
      out.set_actions(v1::GRID_ACTION_SET_NINE);
      break;
  }
  *out.mutable_start() = ToProto(spec.start);
  for (Cell c : spec.goals) *out.add_goals() = ToProto(c);
  for (Cell c : spec.obstacles) *out.add_obstacles() = ToProto(c);
  out.set_horizon(spec.horizon);
  return out;
}

// The actions of a run: indices, names if asked, digits where the alphabet
// has them (FormatDigits).
template <typename Run>
void FillActions(const std::vector<int>& actions, const Automaton& automaton,
                 bool include_action_names, Run* out) {
  for (int a : actions) {
    out->add_actions(a);
    if (include_action_names) {
      out->add_action_names(automaton.action_names()[a]);
    }
  }
  if (std::optional<std::string> digits =
          FormatDigits(actions, automaton.num_actions())) {
    out->set_digits(*digits);
  }
}

// Upper bounds of protobuf's encoding: a tag and a length prefix, a varint
// of 32 and of 64 bits, a double with its tag.
constexpr int64_t kFieldOverhead = 6;
// One Cell in a repeated field: tag, length, two varints.
constexpr int64_t kCellBytes = 2 + 2 * (1 + 5);
constexpr int64_t kVarint32 = 5;
constexpr int64_t kVarint64 = 10;
constexpr int64_t kTaggedDouble = 9;
// The scalar fields of a message beside its repeated ones, at most: a run
// or a SolveOptimalResponse; a Summary (progress, stop reason, optimal
// reward...) or a ScapResult.
constexpr int64_t kFixedFieldsBytes = 256;
constexpr int64_t kLargeFixedFieldsBytes = 512;
// A ScapResult's per-stage fields: its length and admissible count.
constexpr int64_t kScapStageBytes = 20;
// An EstimateComplexityResponse: its estimator, each result (a double in a
// sub-message), each block term beside its digits (count, bits, framing).
constexpr int64_t kEstimateFixedBytes = 64;
constexpr int64_t kEstimateResultBytes = 12;
constexpr int64_t kBlockTermBytes = 24;

int64_t ActionNamesBytes(const Automaton& automaton) {
  int64_t bytes = 0;
  for (const std::string& name : automaton.action_names()) {
    bytes += kFieldOverhead + static_cast<int64_t>(name.size());
  }
  return bytes;
}

int64_t GridBytes(const ResolvedAutomaton& automaton) {
  if (!automaton.grid.has_value()) return 0;
  if (automaton.map == nullptr) {
    return static_cast<int64_t>(ToProto(*automaton.grid).ByteSizeLong());
  }
  // The room without its obstacles, plus the map's text (not copied).
  GridSpec room = *automaton.grid;
  room.obstacles.clear();
  return static_cast<int64_t>(ToProto(room).ByteSizeLong()) + kFieldOverhead +
         static_cast<int64_t>(automaton.map->size());
}

}  // namespace

absl::StatusOr<ResolvedAutomaton> ResolveAutomaton(const v1::Automaton& proto,
                                                   int64_t max_automaton_size,
                                                   BuildReservation reserve) {
  absl::StatusOr<ResolvedAutomaton> out;
  switch (proto.kind_case()) {
    case v1::Automaton::kInline:
      out = ResolveInline(proto.inline_(), max_automaton_size, reserve);
      break;
    case v1::Automaton::kGrid:
      out = ResolveGrid(proto.grid(), max_automaton_size, reserve);
      break;
    case v1::Automaton::KIND_NOT_SET:
      return absl::InvalidArgumentError(
          "automaton must be set: give automaton.inline or automaton.grid");
  }
  if (!out.ok()) return out.status();
  google::protobuf::io::StringOutputStream stream(&out->content_key);
  {  // the stream trims the key to what was written when it ends
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    proto.SerializeToCodedStream(&coded);
  }
  return out;
}

absl::StatusOr<EstimatorRequest> ToCore(const v1::Estimator& proto) {
  if (absl::Status s = CheckEnum(proto.kind(), "estimator.kind"); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckEnum(proto.partition(), "estimator.partition");
      !s.ok()) {
    return s;
  }
  EstimatorRequest request;
  request.kind = proto.kind() == v1::ESTIMATOR_KIND_LZ76 ? EstimatorKind::kLz76
                                                         : EstimatorKind::kBdm;
  request.table = proto.table();
  request.partition = ToCore(proto.partition());
  if (proto.has_block()) request.block = proto.block();
  if (proto.has_min_length()) request.min_length = proto.min_length();
  if (proto.has_shift()) request.shift = proto.shift();
  if (proto.has_alphabet()) request.alphabet = proto.alphabet();
  return request;
}

v1::Estimator ToProto(const BuiltEstimator& built) {
  v1::Estimator e;
  if (built.bdm == nullptr) {
    e.set_kind(v1::ESTIMATOR_KIND_LZ76);
    e.set_alphabet(built.estimator->alphabet());
    return e;
  }
  const BdmConfig& config = built.bdm->config();
  e.set_kind(v1::ESTIMATOR_KIND_BDM);
  e.set_table(built.table->name());
  e.set_partition(ToProto(config.partition));
  e.set_block(config.block);
  if (config.partition == Partition::kRecursive) {
    e.set_min_length(config.min_length);
  }
  if (config.partition == Partition::kCorrelated) e.set_shift(config.shift);
  e.set_alphabet(built.table->alphabet());
  return e;
}

BudgetRequest ToCore(const v1::SearchBudget& proto) {
  BudgetRequest out;
  if (proto.has_max_results()) out.max_results = proto.max_results();
  if (proto.has_max_nodes()) out.max_nodes = proto.max_nodes();
  if (proto.has_max_memory_bytes()) {
    out.max_memory_bytes = proto.max_memory_bytes();
  }
  return out;
}

absl::StatusOr<ScapRequest> ToCore(const v1::ScapRequest& proto) {
  if (proto.constraint_case() == v1::ScapRequest::CONSTRAINT_NOT_SET) {
    return absl::InvalidArgumentError(
        "constraint must be set: give hard or soft");
  }
  ScapRequest out;
  if (proto.has_stage_length()) out.stage_length = proto.stage_length();
  out.hard = proto.constraint_case() == v1::ScapRequest::kHard;
  if (out.hard) {
    const v1::ScapHard& hard = proto.hard();
    if (absl::Status s = CheckEnum(hard.method(), "hard.method"); !s.ok()) {
      return s;
    }
    out.limits.assign(hard.limits().begin(), hard.limits().end());
    out.search = hard.method() == v1::ADMISSIBLE_METHOD_SEARCH;
    if (hard.has_margin()) out.margin = hard.margin();
  } else {
    out.betas.assign(proto.soft().betas().begin(), proto.soft().betas().end());
  }
  return out;
}

std::vector<Cell> ToCore(
    const google::protobuf::RepeatedPtrField<v1::Cell>& cells) {
  std::vector<Cell> out;
  out.reserve(cells.size());
  for (const v1::Cell& c : cells) out.push_back(ToCore(c));
  return out;
}

v1::GridWorld GridAsBuilt(const ResolvedAutomaton& automaton) {
  if (automaton.map == nullptr) return ToProto(*automaton.grid);
  // A map's blocked cells travel as the map: never as a message per cell.
  GridSpec room = *automaton.grid;
  room.obstacles.clear();
  v1::GridWorld out = ToProto(room);
  out.set_map(*automaton.map);
  return out;
}

void AppendCells(const GridSpec& grid, absl::Span<const StateId> states,
                 google::protobuf::RepeatedPtrField<v1::Cell>* out) {
  for (StateId s : states) *out->Add() = ToProto(GridCell(grid, s));
}

void AppendStateCells(const GridSpec& grid,
                      google::protobuf::RepeatedPtrField<v1::Cell>* out) {
  const int64_t states = int64_t{grid.width} * grid.height;
  out->Reserve(static_cast<int>(states));
  for (int64_t s = 0; s < states; ++s) {
    *out->Add() = ToProto(GridCell(grid, static_cast<StateId>(s)));
  }
}

void FillSolution(const PlanResult& r, const ResolvedAutomaton& automaton,
                  bool include_action_names, v1::Solution* out) {
  out->set_rank(r.rank);
  FillActions(r.actions, *automaton.automaton, include_action_names, out);
  for (StateId s : r.states) out->add_states(static_cast<int32_t>(s));
  if (automaton.grid.has_value()) {
    AppendCells(*automaton.grid, r.states, out->mutable_cells());
  }
  out->set_reward(r.reward);
  out->set_complexity(r.complexity);
  out->set_objective(r.objective);
  out->set_nodes_expanded(r.nodes_expanded);
  out->set_elapsed_seconds(absl::ToDoubleSeconds(r.elapsed));
}

void FillProgress(const SearchStats& stats, v1::Progress* out) {
  out->set_nodes_expanded(stats.nodes_expanded);
  out->set_nodes_generated(stats.nodes_generated);
  out->set_frontier(stats.open);
  out->set_memory_bytes(stats.memory_bytes);
  out->set_solutions(stats.results);
  out->set_elapsed_seconds(absl::ToDoubleSeconds(stats.elapsed));
}

v1::StopReason ToProto(StopReason reason) {
  switch (reason) {
    case StopReason::kFoundK:
      return v1::STOP_REASON_FOUND_K;
    case StopReason::kExhausted:
      return v1::STOP_REASON_EXHAUSTED;
    case StopReason::kNodeLimit:
      return v1::STOP_REASON_NODE_LIMIT;
    case StopReason::kMemoryLimit:
      return v1::STOP_REASON_MEMORY_LIMIT;
    case StopReason::kDeadline:
      return v1::STOP_REASON_DEADLINE;
    case StopReason::kCancelled:
      return v1::STOP_REASON_CANCELLED;
    case StopReason::kNone:
      break;
  }
  return v1::STOP_REASON_UNSPECIFIED;
}

void FillScapPlan(int32_t start, const ScapPlan* plan,
                  const ResolvedAutomaton& automaton, bool include_action_names,
                  v1::ScapPlan* out) {
  const GridSpec* grid = automaton.room();
  out->set_start_state(start);
  if (grid != nullptr) {
    *out->mutable_start_cell() =
        ToProto(GridCell(*grid, static_cast<StateId>(start)));
  }
  if (plan == nullptr) return;
  out->set_feasible(true);
  FillActions(plan->actions, *automaton.automaton, include_action_names, out);
  for (StateId s : plan->states) out->add_states(s);
  if (grid != nullptr) AppendCells(*grid, plan->states, out->mutable_cells());
  out->set_reward(plan->reward);
  for (double c : plan->stage_complexity) out->add_stage_complexity(c);
  out->set_objective(plan->objective);
}

void FillTableInfo(const CtmTable& table, v1::TableInfo* info) {
  info->set_name(table.name());
  info->set_alphabet(table.alphabet());
  info->set_max_length(table.max_length());
  info->set_rows(table.rows());
  for (int n = 1; n <= table.max_length(); ++n) {
    info->add_rows_per_length(table.rows(n));
  }
  const CtmProvenance& p = table.provenance();
  v1::TableProvenance* out = info->mutable_provenance();
  out->set_method(p.method);
  out->set_states(p.states);
  out->set_symbols(p.symbols);
  out->set_samples(p.samples);
  out->set_halting(p.halting);
  out->set_step_limit(p.step_limit);
  out->set_seed(p.seed);
  out->set_source(p.source);
}

void FillLimits(const ServerLimits& l, v1::ServerLimits* out) {
  out->set_max_batch_sequences(l.max_batch_sequences);
  out->set_max_sequence_length(l.max_sequence_length);
  out->set_max_message_bytes(l.max_message_bytes);
  out->set_max_automaton_size(l.max_automaton_size);
  out->set_max_results(l.max_results);
  out->set_max_nodes(l.max_nodes);
  out->set_max_memory_bytes(l.max_memory_bytes);
  out->set_max_concurrent_searches(l.max_concurrent_searches);
  out->set_max_server_memory_bytes(l.max_server_memory_bytes);
  out->set_max_response_bytes(l.max_response_bytes);
}

int64_t RunBytes(const Automaton& automaton, bool grid, bool names) {
  const int64_t steps = automaton.steps();
  int64_t longest_name = 0;
  for (const std::string& name : automaton.action_names()) {
    longest_name = std::max<int64_t>(longest_name, name.size());
  }
  // Packed action indices (< 64: one byte), one digit each, states.
  int64_t bytes = kFixedFieldsBytes + steps * 2 + (steps + 1) * kVarint32;
  if (grid) bytes += (steps + 1) * kCellBytes;
  if (names) bytes += steps * (kFieldOverhead + longest_name);
  return bytes;
}

int64_t SummaryBytes(const ResolvedAutomaton& automaton, bool bfs_path,
                     bool include_action_names) {
  const Automaton& m = *automaton.automaton;
  return kLargeFixedFieldsBytes + ActionNamesBytes(m) + GridBytes(automaton) +
         (bfs_path ? RunBytes(m, /*grid=*/true, include_action_names) : 0);
}

int64_t SolveOptimalResponseBytes(const ResolvedAutomaton& automaton,
                                  bool include_values,
                                  bool include_optimal_actions) {
  const Automaton& m = *automaton.automaton;
  const int64_t states = m.num_states();
  const int64_t value_bytes =
      kTaggedDouble + (automaton.grid.has_value() ? kCellBytes : 0);
  return kFixedFieldsBytes + GridBytes(automaton) +
         (include_values ? states * value_bytes : 0) +
         (include_optimal_actions ? int64_t{m.steps()} * states * kVarint64
                                  : 0);
}

int64_t ScapResultBytes(const ResolvedAutomaton& automaton, int stages,
                        int64_t starts, bool include_values,
                        bool include_action_names) {
  const Automaton& m = *automaton.automaton;
  const bool grid = automaton.grid.has_value();
  const int64_t value_bytes = kTaggedDouble + (grid ? kCellBytes : 0);
  return kLargeFixedFieldsBytes + GridBytes(automaton) + ActionNamesBytes(m) +
         int64_t{stages} * kScapStageBytes +
         (include_values ? int64_t{m.num_states()} * value_bytes : 0) +
         starts * (RunBytes(m, grid, include_action_names) +
                   int64_t{stages} * kTaggedDouble);
}

int64_t EstimateResponseBytes(
    const google::protobuf::RepeatedPtrField<std::string>& sequences,
    int block) {
  int64_t bytes =
      kEstimateFixedBytes + int64_t{sequences.size()} * kEstimateResultBytes;
  if (block > 0) {
    for (const std::string& digits : sequences) {
      bytes += static_cast<int64_t>(digits.size()) * (kBlockTermBytes + block);
    }
  }
  return bytes;
}

absl::Status CheckResponseBytes(int64_t bytes, const ServerLimits& limits,
                                const char* what, const char* remedy) {
  if (bytes <= limits.max_response_bytes) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("%s would be about %d bytes, more than this server's "
                      "--max_response_bytes = %d; reduce %s",
                      what, bytes, limits.max_response_bytes, remedy));
}

}  // namespace kplan::server
