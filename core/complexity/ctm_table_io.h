// Reading and writing CtmTable files.
//
// Two formats:
//  * TSV (the published export): '#' comment lines, then "string<TAB>bits"
//    rows of normalized strings. The alphabet is not in the file: it is given,
//    or read from a "-b<m>-" part of the file name, or else the largest digit
//    + 1.
//  * Binary (kplan's own, little-endian, versioned): see ctm_table_io.cc for
//    the layout. Loads a million-row table in a few milliseconds.
// LoadCtmTable() and ParseCtmTable() pick the format from the first bytes.
#ifndef KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_
#define KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/complexity/ctm_table.h"

namespace kplan {

// File name extension of the binary format.
inline constexpr absl::string_view kCtmBinaryExtension = ".kctm";

// Table name for a file: its base name without extension
// ("data/ctm/ctm-b5-d12.kctm" -> "ctm-b5-d12").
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
absl::StatusOr<CtmTable> LoadCtmTable(const std::string& path,
                                      int tsv_alphabet = 0);

std::string SerializeCtmTsv(const CtmTable& table);
std::string SerializeCtmBinary(const CtmTable& table);

// Writes atomically (temporary file + rename).
absl::Status WriteCtmTable(const CtmTable& table, const std::string& path);

}  // namespace kplan

#endif  // KPLAN_CORE_COMPLEXITY_CTM_TABLE_IO_H_
