// Flags shared by the kplan subcommands that build requests: the estimator,
// the grid-world shortcuts, search budgets, and --spec files (a request
// message in protobuf's JSON mapping, which the flags then override). Flags
// not given leave the request's fields as they are; a value out of range is
// INVALID_ARGUMENT naming the flag and the value given.
#ifndef KPLAN_CLIENT_REQUEST_FLAGS_H_
#define KPLAN_CLIENT_REQUEST_FLAGS_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/message.h"
#include "kplan/v1/automaton.pb.h"
#include "kplan/v1/complexity.pb.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

// Sets the estimator fields whose flags were given (--estimator, --table,
// --partition, --block, --min_length, --shift).
absl::Status ApplyEstimatorFlags(v1::Estimator* estimator);

// Builds or amends the automaton from --preset, --grid, --width, --height,
// --actions, --goal, --start, --obstacles, --map, --horizon. OK and unchanged
// if none is given. --goal corner|center sets GridWorld.goal_position: the
// server places the goal in the room it builds.
absl::Status ApplyGridFlags(v1::Automaton* automaton);

// The content of a .map file (the server parses it); the error names --map.
absl::StatusOr<std::string> ReadMapFile(const std::string& path);

// --k, --max_nodes, --max_memory_bytes.
absl::Status ApplyBudgetFlags(v1::SearchBudget* budget);

// Reads --spec (if given) into `request` with protobuf's JSON parser.
absl::Status LoadSpec(google::protobuf::Message* request);

// Parses "X,Y" (1-based) into a cell; the error names `flag`.
absl::Status ParseCell(absl::string_view flag, absl::string_view text,
                       v1::Cell* cell);
// Parses "X,Y;X,Y;..." (empty parts skipped).
absl::StatusOr<std::vector<v1::Cell>> ParseCells(absl::string_view flag,
                                                 absl::string_view text);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_REQUEST_FLAGS_H_
