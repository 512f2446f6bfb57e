// Reading a whole file with a bound on its size: every whole-file read of
// the libraries and binaries (tables, maps, specs, scenarios, sequences, PEM
// files, /proc) goes through it, so that no file named on a command line or
// found in a folder makes a process allocate without bound, and every
// failure names the file.
//
// Plain functions; thread-safe.
#ifndef KPLAN_CORE_UTIL_READ_FILE_H_
#define KPLAN_CORE_UTIL_READ_FILE_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace kplan {

// The bound for files given as input: CTM tables and counts, maps, specs,
// scenarios and sequence files (above any of them, far below memory).
inline constexpr int64_t kMaxInputFileBytes = int64_t{1} << 30;
// The bound for the small text files of /proc and /sys.
inline constexpr int64_t kMaxProcFileBytes = int64_t{1} << 20;

// The contents of the file at `path`, at most `max_bytes` bytes. Errors
// name the file as "<what>=<path>" ("--map=rooms.map"), or `path` alone when
// `what` is empty:
//   cannot open or read: the code of errno (NOT_FOUND, PERMISSION_DENIED,
//     ...), "<file>: cannot read the file: <strerror>";
//   larger than max_bytes: INVALID_ARGUMENT, "<file>: the file is larger
//     than <max_bytes> bytes".
// Reads to the end, so files that report no size (/proc, pipes) work.
absl::StatusOr<std::string> ReadFileBounded(absl::string_view path,
                                            int64_t max_bytes,
                                            absl::string_view what = "");

}  // namespace kplan

#endif  // KPLAN_CORE_UTIL_READ_FILE_H_
