// Flags shared by the kplan subcommands that build requests: the estimator,
// the grid-world shortcuts, search budgets, and --spec files (a request
// message in protobuf's JSON mapping, which the flags then override): each
// group declared once, with the rules its values must meet (checked as the
// command line is parsed), and applied to a request. Flags not given leave
// the request's fields as they are.
#ifndef KPLAN_CLIENT_REQUEST_FLAGS_H_
#define KPLAN_CLIENT_REQUEST_FLAGS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/command_line.h"
#include "google/protobuf/message.h"
#include "kplan/v1/automaton.pb.h"
#include "kplan/v1/complexity.pb.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

// --estimator, --table, --partition, --block, --min_length, --shift.
struct EstimatorFlags {
  std::string estimator, table, partition;
  std::optional<int> block, min_length, shift;
};
void AddEstimatorFlags(Command& command, EstimatorFlags* flags);
// Sets the estimator fields whose flags were given.
void ApplyEstimatorFlags(const EstimatorFlags& flags, v1::Estimator* estimator);

// --spec and the grid-world shortcuts.
struct AutomatonFlags {
  std::string spec, preset, actions, goal, start, obstacles, map;
  std::optional<int> grid, width, height, horizon;
};
void AddAutomatonFlags(Command& command, AutomatonFlags* flags);
// Builds or amends the automaton from --preset, --grid, --width, --height,
// --actions, --goal, --start, --obstacles, --map, --horizon. OK and unchanged
// if none is given. --goal corner|center sets GridWorld.goal_position: the
// server places the goal in the room it builds.
absl::Status ApplyGridFlags(const AutomatonFlags& flags,
                            v1::Automaton* automaton);
// Reads --spec (if given) into `request` with protobuf's JSON parser.
absl::Status LoadSpec(const AutomatonFlags& flags,
                      google::protobuf::Message* request);

// The content of a .map file (the server parses it); the error names --map.
absl::StatusOr<std::string> ReadMapFile(const std::string& path);

// --k (unless `with_k` is false), --max_nodes, --max_memory_bytes.
struct BudgetFlags {
  std::optional<int64_t> k, max_nodes, max_memory_bytes;
};
void AddBudgetFlags(Command& command, BudgetFlags* flags, bool with_k);
void ApplyBudgetFlags(const BudgetFlags& flags, v1::SearchBudget* budget);

// --mode paper|exact of a COPS request (cops, loadtest); applied: the flag,
// else the spec's mode, else paper.
void AddCopsModeFlag(Command& command, std::string* mode);
void ApplyCopsModeFlag(const std::string& mode, v1::CopsRequest* request);

// Parses "X,Y" (1-based) into a cell; the error names `flag`.
absl::Status ParseCell(absl::string_view flag, absl::string_view text,
                       v1::Cell* cell);
// Parses "X,Y;X,Y;..." (empty parts skipped).
absl::StatusOr<std::vector<v1::Cell>> ParseCells(absl::string_view flag,
                                                 absl::string_view text);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_REQUEST_FLAGS_H_
