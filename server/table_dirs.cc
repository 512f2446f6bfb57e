#include "server/table_dirs.h"

#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/complexity/ctm_table_io.h"

namespace kplan::server {
namespace {

// From a checkout's data/ctm to the file that marks the checkout.
constexpr char kCheckoutMarker[] = "../../proto/kplan/v1/planner.proto";

// `p` without "." and ".." and without a trailing separator.
std::filesystem::path Normal(const std::filesystem::path& p) {
  std::filesystem::path normal = p.lexically_normal();
  if (!normal.has_filename() && normal.has_parent_path() &&
      normal != normal.root_path()) {
    normal = normal.parent_path();
  }
  return normal;
}

}  // namespace

std::vector<TableDirCandidate> TableDirCandidates(
    const std::filesystem::path& executable, const TableDirLayout& layout) {
  const std::filesystem::path exe_dir = executable.parent_path();
  std::vector<TableDirCandidate> candidates;
  auto add = [&](const std::string& relative, const char* marker) {
    if (relative.empty()) return;
    TableDirCandidate c;
    c.dir = Normal(exe_dir / relative);
    if (marker != nullptr) c.marker = Normal(c.dir / marker);
    for (const TableDirCandidate& seen : candidates) {
      if (seen.dir == c.dir) return;
    }
    candidates.push_back(std::move(c));
  };
  add(layout.installed, nullptr);
  add(layout.checkout, kCheckoutMarker);
  return candidates;
}

bool HasTableFile(const std::filesystem::path& dir) {
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (it->is_regular_file(ec) && (absl::EndsWith(name, kCtmBinaryExtension) ||
                                    absl::EndsWith(name, ".tsv"))) {
      return true;
    }
  }
  return false;
}

absl::StatusOr<std::filesystem::path> FirstTableDir(
    const std::vector<TableDirCandidate>& candidates) {
  std::vector<std::string> looked_in;
  for (const TableDirCandidate& c : candidates) {
    std::error_code ec;
    std::string why;
    if (!c.marker.empty() && !std::filesystem::exists(c.marker, ec)) {
      why = absl::StrCat("not in a kplan checkout: no ", c.marker.string());
    } else if (!std::filesystem::is_directory(c.dir, ec)) {
      why = "no such folder";
    } else if (!HasTableFile(c.dir)) {
      why = "no *.kctm or *.tsv file";
    } else {
      return c.dir;
    }
    looked_in.push_back(absl::StrCat(c.dir.string(), " (", why, ")"));
  }
  if (looked_in.empty()) return absl::NotFoundError("no folder to look in");
  return absl::NotFoundError(
      absl::StrCat("looked in ", absl::StrJoin(looked_in, ", ")));
}

absl::StatusOr<std::filesystem::path> ExecutablePath() {
  std::error_code ec;
  std::filesystem::path exe =
      std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    return absl::NotFoundError(
        absl::StrCat("cannot tell where the executable is (/proc/self/exe): ",
                     ec.message()));
  }
  // A binary replaced or removed while it runs reads "PATH (deleted)".
  constexpr absl::string_view kDeleted = " (deleted)";
  if (const std::string text = exe.string();
      absl::EndsWith(text, kDeleted) && !std::filesystem::exists(exe, ec)) {
    exe = text.substr(0, text.size() - kDeleted.size());
  }
  return exe;
}

}  // namespace kplan::server
