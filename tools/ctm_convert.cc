// kplan-ctm-convert: converts a CTM table between TSV and kplan's binary
// format. The output format follows the output file's extension (.tsv or
// .kctm); the input format is detected from the file's contents.
//
//   kplan-ctm-convert [--alphabet M] IN OUT
#include <cstdio>
#include <cstdlib>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/string_view.h"
#include "core/complexity/ctm_table_io.h"

int main(int argc, char** argv) {
  int alphabet = 0;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    absl::string_view arg = argv[i];
    if (arg == "--alphabet" && i + 1 < argc) {
      if (!absl::SimpleAtoi(argv[++i], &alphabet)) {
        std::fprintf(stderr, "--alphabet must be an integer, got %s\n",
                     argv[i]);
        return 2;
      }
    } else if (arg == "-h" || arg == "--help") {
      paths.clear();
      break;
    } else {
      paths.emplace_back(arg);
    }
  }
  if (paths.size() != 2) {
    std::fprintf(stderr,
                 "usage: kplan-ctm-convert [--alphabet M] IN OUT\n"
                 "  converts between TSV (.tsv) and binary (.kctm) CTM "
                 "tables;\n  --alphabet overrides the alphabet of a TSV "
                 "input.\n");
    return 2;
  }
  absl::StatusOr<kplan::CtmTable> table =
      kplan::LoadCtmTable(paths[0], alphabet);
  if (!table.ok()) {
    std::fprintf(stderr, "%s\n", std::string(table.status().message()).c_str());
    return 1;
  }
  if (absl::Status s = kplan::WriteCtmTable(*table, paths[1]); !s.ok()) {
    std::fprintf(stderr, "%s\n", std::string(s.message()).c_str());
    return 1;
  }
  std::printf("%s: alphabet %d, lengths 1..%d, %llu rows -> %s\n",
              table->name().c_str(), table->alphabet(), table->max_length(),
              static_cast<unsigned long long>(table->rows()), paths[1].c_str());
  return 0;
}
