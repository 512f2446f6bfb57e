#include "core/complexity/ctm_table_set.h"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/complexity/ctm_table_io.h"
#include "core/util/parallel_for.h"
#include "core/util/quote.h"

namespace kplan {
namespace {

// File paths in messages are shown whole (the file name is at the end).
constexpr size_t kMaxPathBytes = 4096;

}  // namespace

absl::Status CtmTableSet::AddDirectory(const std::string& dir) {
  std::error_code ec;
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string path = entry.path().string();
    if (entry.is_regular_file() && (absl::EndsWith(path, kCtmBinaryExtension) ||
                                    absl::EndsWith(path, ".tsv"))) {
      paths.push_back(path);
    }
  }
  if (ec) {
    return absl::NotFoundError(absl::StrCat("cannot read CTM directory ",
                                            Quote(dir), ": ", ec.message()));
  }
  std::sort(paths.begin(), paths.end());
  // Files are decoded on up to hardware_concurrency threads (start-up time
  // is mostly decoding) and added in name order, so the set, and the first
  // error reported, do not depend on the threads.
  std::vector<absl::StatusOr<CtmTable>> loaded;
  loaded.reserve(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    loaded.emplace_back(absl::UnknownError("not loaded"));
  }
  ParallelFor(static_cast<int>(std::thread::hardware_concurrency()), 0,
              paths.size(),
              [&](int, uint64_t i) { loaded[i] = LoadCtmTable(paths[i]); });
  for (size_t i = 0; i < paths.size(); ++i) {
    if (!loaded[i].ok()) return loaded[i].status();
    if (absl::Status s = Add(
            std::make_shared<const CtmTable>(*std::move(loaded[i])), paths[i]);
        !s.ok()) {
      return s;
    }
  }
  return absl::OkStatus();
}

absl::Status CtmTableSet::AddFile(const std::string& path) {
  absl::StatusOr<CtmTable> table = LoadCtmTable(path);
  if (!table.ok()) return table.status();
  return Add(std::make_shared<const CtmTable>(*std::move(table)), path);
}

absl::Status CtmTableSet::Add(std::shared_ptr<const CtmTable> table) {
  return Add(std::move(table), "");
}

absl::Status CtmTableSet::Add(std::shared_ptr<const CtmTable> table,
                              const std::string& path) {
  const std::string name = table->name();
  if (!tables_.emplace(name, std::move(table)).second) {
    // A table is named after its file: say which two files collide.
    const auto first = files_.find(name);
    std::string message =
        absl::StrCat("a CTM table named ", Quote(name), " is already loaded");
    if (first != files_.end()) {
      absl::StrAppend(&message, " from ", Quote(first->second, kMaxPathBytes));
    }
    if (!path.empty()) {
      absl::StrAppend(&message, "; ", Quote(path, kMaxPathBytes),
                      " has the same name");
    }
    absl::StrAppend(&message,
                    " (a table is named after its file: rename one of them)");
    return absl::AlreadyExistsError(message);
  }
  if (!path.empty()) files_.emplace(name, path);
  return absl::OkStatus();
}

std::shared_ptr<const CtmTable> CtmTableSet::Find(
    const std::string& name) const {
  auto it = tables_.find(name);
  return it == tables_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<const CtmTable>> CtmTableSet::List() const {
  std::vector<std::shared_ptr<const CtmTable>> out;
  for (const auto& [name, table] : tables_) out.push_back(table);
  return out;
}

std::string CtmTableSet::Names() const {
  std::vector<std::string> names;
  for (const auto& [name, table] : tables_) names.push_back(name);
  return absl::StrJoin(names, ", ");
}

}  // namespace kplan
