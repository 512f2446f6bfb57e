// Renderings of planning results for people and scripts: ASCII rooms, SVG
// figures like the paper's (trajectories, Fig. 1; value heat maps with
// trajectories, Figs. 2-3) and JSON lines. Pure functions.
#ifndef KPLAN_CLIENT_RENDER_H_
#define KPLAN_CLIENT_RENDER_H_

#include <string>
#include <vector>

#include "kplan/v1/automaton.pb.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

using Path = std::vector<v1::Cell>;

// The room, '.' free, '#' obstacle, 'G' goal, 'S' start, and the path drawn
// with the step index (mod 10) of its last visit to each cell.
std::string AsciiRoom(const v1::GridWorld& grid, const Path& path);

// Small multiples: one panel per path with its title.
std::string SvgTrajectories(const v1::GridWorld& grid,
                            const std::vector<Path>& paths,
                            const std::vector<std::string>& titles);

// Cells coloured by value (blue low, red high; -inf grey) with paths on top.
std::string SvgHeatMap(const v1::GridWorld& grid,
                       const std::vector<double>& values,
                       const std::vector<Path>& paths,
                       const std::vector<std::string>& labels,
                       const std::string& title);

// One JSON object: rank, complexity, reward, objective, actions (names),
// digits, states, cells ([x, y] pairs), nodes_expanded, elapsed_seconds.
// The names are the solution's own (the request set include_action_names)
// or else `action_names[action]` (Summary.action_names, when known).
std::string JsonSolution(
    const v1::Solution& solution,
    const google::protobuf::RepeatedPtrField<std::string>& action_names = {});

// The Summary of a Cops or Plan stream as {"summary":{...}}: stop_reason,
// solutions, nodes_expanded, elapsed_seconds, optimal_reward,
// bytes_per_node, action_names.
std::string JsonSearchSummary(const v1::Summary& summary);

// The stop reason without its STOP_REASON_ prefix ("NODE_LIMIT").
std::string StopName(v1::StopReason reason);

// For a search that stopped on its node or memory budget (a normal end:
// the stream's status is OK), one line saying so: which budget, the flag
// that sets it, and that the sequences found are valid but more may exist
// (or that none was found yet).
// Empty for every other stop reason.
std::string BudgetStopNote(const v1::Summary& summary);

// One JSON object per SCAP plan: start_state, feasible, reward, objective,
// stage_complexity, actions (names), digits, states, cells. The names are
// the plan's own or else `action_names[action]` (ScapResult.action_names).
std::string JsonScapPlan(
    const v1::ScapPlan& plan,
    const google::protobuf::RepeatedPtrField<std::string>& action_names = {});

// The SCAP result's summary: admissible_sequences and stage_lengths per
// stage, elapsed_seconds, and V_0 of every state when `values`.
std::string JsonScapSummary(const v1::ScapResult& result, bool values);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_RENDER_H_
