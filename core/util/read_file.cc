#include "core/util/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace kplan {
namespace {

// Closes the descriptor on every return.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

absl::Status ErrnoError(int error, absl::string_view file) {
  return absl::Status(
      absl::ErrnoToStatusCode(error),
      absl::StrCat(file, ": cannot read the file: ", std::strerror(error)));
}

}  // namespace

absl::StatusOr<std::string> ReadFileBounded(absl::string_view path,
                                            int64_t max_bytes,
                                            absl::string_view what) {
  const std::string file =
      what.empty() ? std::string(path) : absl::StrCat(what, "=", path);
  max_bytes = std::max<int64_t>(max_bytes, 0);
  const Fd fd(::open(std::string(path).c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) return ErrnoError(errno, file);
  const auto too_large = [&] {
    return absl::InvalidArgumentError(
        absl::StrCat(file, ": the file is larger than ", max_bytes, " bytes"));
  };
  std::string text;
  // One allocation for a regular file; the loop below still reads to the
  // end (the file may grow, or report size 0 as /proc does).
  struct stat st;
  if (::fstat(fd.get(), &st) == 0 && S_ISREG(st.st_mode)) {
    if (st.st_size > max_bytes) return too_large();
    text.reserve(static_cast<size_t>(st.st_size) + 1);
  }
  constexpr size_t kStep = size_t{64} << 10;
  size_t used = 0;
  while (true) {
    if (static_cast<int64_t>(used) > max_bytes) return too_large();
    // Within what is reserved (no copy of what was read), and at most one
    // byte past the bound, to tell "exactly max_bytes" from "more".
    size_t room = kStep;
    if (text.capacity() > used) room = std::min(room, text.capacity() - used);
    room = static_cast<size_t>(
        std::min<int64_t>(room, max_bytes - static_cast<int64_t>(used) + 1));
    text.resize(used + room);
    const ssize_t got = ::read(fd.get(), text.data() + used, room);
    if (got < 0) {
      if (errno == EINTR) continue;
      return ErrnoError(errno, file);
    }
    if (got == 0) break;
    used += static_cast<size_t>(got);
  }
  text.resize(used);
  return text;
}

}  // namespace kplan
