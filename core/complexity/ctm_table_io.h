// Reading and writing CtmTable files.
//
// Two formats:
//  * TSV (the published export): '#' comment lines, then "string<TAB>bits"
//    rows of normalized strings. The alphabet is not in the file: it is given,
//    or read from a "-b<m>-" part of the file name, or else the largest digit
//    + 1.
//  * Binary (kplan's own, little-endian, versioned; layouts in
//    ctm_table_io.cc). Version 1 stores values; version 2 stores the class
//    counts and sample ranges the values are derived from (CtmCounts), so
//    tables built from disjoint samples can be merged. Loads a million-row
//    table in a few milliseconds.
// LoadCtmTable() and ParseCtmTable() pick the format from the first bytes and
// read every version; LoadCtmCounts() reads counts files only.
#ifndef KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_
#define KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/complexity/ctm_counts.h"
#include "core/complexity/ctm_table.h"

namespace kplan {

// File name extension of the binary format.
inline constexpr absl::string_view kCtmBinaryExtension = ".kctm";

// Table name for a file: its base name without extension
// ("data/ctm/kplan-b5-d12.kctm" -> "kplan-b5-d12").
std::string CtmTableNameFromPath(absl::string_view path);

// alphabet == 0: infer it (see above). Errors name the file and line.
absl::StatusOr<CtmTable> ParseCtmTsv(absl::string_view contents,
                                     std::string name, int alphabet = 0);
absl::StatusOr<CtmTable> ParseCtmBinary(absl::string_view contents,
                                        std::string name);

// Either format from bytes in memory, picked from the first bytes (the
// binary magic, else TSV); tsv_alphabet as ParseCtmTsv's alphabet.
absl::StatusOr<CtmTable> ParseCtmTable(absl::string_view contents,
                                       std::string name, int tsv_alphabet = 0);

// Reads either format (ParseCtmTable); the table is named after the file.
// The Load functions refuse files above kMaxInputFileBytes (read_file.h).
absl::StatusOr<CtmTable> LoadCtmTable(const std::string& path,
                                      int tsv_alphabet = 0);

// A version-2 counts file. FAILED_PRECONDITION for a table that stores
// values only (TSV, version 1): it has no counts to merge or extend.
absl::StatusOr<CtmCounts> ParseCtmCounts(absl::string_view contents,
                                         absl::string_view name);
absl::StatusOr<CtmCounts> LoadCtmCounts(const std::string& path);

std::string SerializeCtmTsv(const CtmTable& table);
std::string SerializeCtmBinary(const CtmTable& table);

std::string SerializeCtmCounts(const CtmCounts& counts);

// Write atomically and durably (temporary file, fsync, rename). A table goes
// to TSV if the path ends in ".tsv", else to binary version 1.
absl::Status WriteCtmTable(const CtmTable& table, const std::string& path);
absl::Status WriteCtmCounts(const CtmCounts& counts, const std::string& path);

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_
