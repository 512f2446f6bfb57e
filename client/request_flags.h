// Flags shared by the kplan subcommands that build requests: the estimator,
// the grid-world shortcuts, search budgets, and --spec files (a request
// message in protobuf's JSON mapping, which the flags then override).
#ifndef KPLAN_CLIENT_REQUEST_FLAGS_H_
#define KPLAN_CLIENT_REQUEST_FLAGS_H_

#include <string>

#include "absl/status/status.h"
#include "google/protobuf/message.h"
#include "kplan/v1/automaton.pb.h"
#include "kplan/v1/complexity.pb.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

// Sets the estimator fields whose flags were given (--estimator, --table,
// --partition, --block, --min_length, --shift).
absl::Status ApplyEstimatorFlags(v1::Estimator* estimator);

// Builds or amends the automaton from --preset, --grid, --width, --height,
// --actions, --goal, --start, --obstacles, --horizon. OK and unchanged if
// none is given.
absl::Status ApplyGridFlags(v1::Automaton* automaton);

// --k, --max_nodes, --max_memory_bytes.
void ApplyBudgetFlags(v1::SearchBudget* budget);

// Reads --spec (if given) into `request` with protobuf's JSON parser.
absl::Status LoadSpec(google::protobuf::Message* request);

// Parses "X,Y" into a cell.
absl::Status ParseCell(const std::string& text, v1::Cell* cell);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_REQUEST_FLAGS_H_
