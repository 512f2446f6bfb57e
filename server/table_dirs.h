// Where kplan-server looks for its CTM tables when --ctm_dir is not given:
// folders relative to its own executable, so that an installed tree or a
// build tree finds its tables wherever it has been moved. No absolute path
// is compiled in.
#ifndef KPLAN_SERVER_TABLE_DIRS_H_
#define KPLAN_SERVER_TABLE_DIRS_H_

#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace kplan::server {

// The folders to look in, as paths relative to the folder of the executable
// (both recorded by CMake at configure time); an empty one is skipped.
struct TableDirLayout {
  // The installed tables, e.g. "../share/kplan/ctm" (bin/ next to share/).
  std::string installed;
  // The checkout's data/ctm seen from the binary's folder in its build tree,
  // e.g. "../../data/ctm" for build/bin/kplan-server.
  std::string checkout;
};

// A folder to look in; it counts only if `marker` (when not empty) exists.
struct TableDirCandidate {
  std::filesystem::path dir;
  std::filesystem::path marker;
};

// The folders `executable` looks in, in order: the installed tables, then
// the checkout's data/ctm, which counts only inside a kplan checkout (its
// marker is the checkout's proto/kplan/v1/planner.proto). Paths are
// normalized (no "." or ".."; `executable` should be absolute and resolved,
// as ExecutablePath() gives it); a folder met twice is kept once.
std::vector<TableDirCandidate> TableDirCandidates(
    const std::filesystem::path& executable, const TableDirLayout& layout);

// True if `dir` holds a table file (a regular *.kctm or *.tsv file, what
// CtmTableSet::AddDirectory loads).
bool HasTableFile(const std::filesystem::path& dir);

// The first candidate whose marker exists and that holds a table file;
// NOT_FOUND naming every candidate and why it did not count, e.g.
// "looked in /opt/kplan/share/kplan/ctm (no such folder), /opt/data/ctm (not
// in a kplan checkout: no /opt/proto/kplan/v1/planner.proto)".
absl::StatusOr<std::filesystem::path> FirstTableDir(
    const std::vector<TableDirCandidate>& candidates);

// This process's executable, symbolic links resolved (/proc/self/exe).
absl::StatusOr<std::filesystem::path> ExecutablePath();

}  // namespace kplan::server

#endif  // KPLAN_SERVER_TABLE_DIRS_H_
