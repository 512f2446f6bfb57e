// Renderings of planning results for people: ASCII rooms, SVG figures like
// the paper's (trajectories, Fig. 1; value heat maps with trajectories,
// Figs. 2-3) and names of enum values. Pure functions. (Scripts get the
// messages themselves: client/output.h.)
#ifndef KPLAN_CLIENT_RENDER_H_
#define KPLAN_CLIENT_RENDER_H_

#include <string>
#include <vector>

#include "kplan/v1/automaton.pb.h"
#include "kplan/v1/planning.pb.h"

namespace kplan::client {

using Path = std::vector<v1::Cell>;

// The room's blocked cells: its obstacles, or a map's blocked cells (none
// if the map does not parse: the server has checked it).
std::vector<v1::Cell> BlockedCells(const v1::GridWorld& grid);

// The room, '.' free, '#' obstacle, 'G' goal, 'S' start (the path's first
// cell, or the room's start without a path), and the path drawn with the
// step index (mod 10) of its last visit to each cell.
std::string AsciiRoom(const v1::GridWorld& grid, const Path& path);

// One large panel for a map: blocked cells filled (one rectangle per run of
// a row), the goals, and every path on top in its own colour with its
// title in a legend; `reference` (may be empty), the plain planner's path,
// is drawn dashed under them with `reference_title`.
std::string SvgMap(const v1::GridWorld& grid, const std::vector<Path>& paths,
                   const std::vector<std::string>& titles,
                   const Path& reference, const std::string& reference_title);

// Small multiples: one panel per path with its title.
std::string SvgTrajectories(const v1::GridWorld& grid,
                            const std::vector<Path>& paths,
                            const std::vector<std::string>& titles);

// Cells coloured by value (blue low, red high; -inf and cells without a
// state grey) with paths on top: values[s] is drawn at state_cells[s] (the
// response's state_cells; where several states share a cell, the highest).
std::string SvgHeatMap(
    const v1::GridWorld& grid, const std::vector<double>& values,
    const google::protobuf::RepeatedPtrField<v1::Cell>& state_cells,
    const std::vector<Path>& paths, const std::vector<std::string>& labels,
    const std::string& title);

// The stop reason without its STOP_REASON_ prefix ("NODE_LIMIT"); a value
// this client does not know (from a newer server) as its number ("7").
std::string StopName(v1::StopReason reason);

// For a search that stopped on its node or memory budget (a normal end:
// the stream's status is OK), one line saying so: which budget, the flag
// that sets it, and that the sequences found are valid but more may exist
// (or that none was found yet).
// Empty for every other stop reason.
std::string BudgetStopNote(const v1::Summary& summary);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_RENDER_H_
