#include "support/server_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "gtest/gtest.h"

namespace kplan::testing {
namespace {

// Exit status the sanitizer options of tests/CMakeLists.txt give a report.
constexpr int kSanitizerExitCode = 66;

// True if the log holds a sanitizer report ("SUMMARY: AddressSanitizer: ...",
// LeakSanitizer, UndefinedBehaviorSanitizer, ThreadSanitizer).
bool HasSanitizerReport(absl::string_view log) {
  for (size_t at = log.find("SUMMARY: "); at != absl::string_view::npos;
       at = log.find("SUMMARY: ", at + 1)) {
    const absl::string_view line = log.substr(at, log.find('\n', at) - at);
    if (absl::StrContains(line, "Sanitizer")) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::Start(
    const std::string& binary, const std::vector<std::string>& flags,
    absl::Duration startup_timeout) {
  // No prefaulted arena: tests start hundreds of servers and touching
  // 256 MiB costs each ~0.5 s (more under the sanitizers). fault_test turns
  // it back on (a later flag wins) to test it.
  std::vector<std::string> all = {"--arena_prefault_bytes=0"};
  all.insert(all.end(), flags.begin(), flags.end());
  return Exec(binary, all, startup_timeout);
}

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::StartAsDeployed(
    const std::string& binary, const std::vector<std::string>& flags,
    absl::Duration startup_timeout) {
  return Exec(binary, flags, startup_timeout);
}

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::Exec(
    const std::string& binary, const std::vector<std::string>& flags,
    absl::Duration startup_timeout) {
  static int counter = 0;
  auto server = std::unique_ptr<ServerProcess>(new ServerProcess());
  server->log_path_ =
      (std::filesystem::temp_directory_path() /
       absl::StrCat("kplan-server-", ::getpid(), "-", counter++, ".log"))
          .string();
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return absl::InternalError("pipe failed");
  std::vector<std::string> args = {binary, "--host=127.0.0.1", "--port=0",
                                   "--metrics_port=0"};
  args.insert(args.end(), flags.begin(), flags.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError("fork failed");
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    const int log =
        open(server->log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) dup2(log, STDERR_FILENO);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  close(fds[1]);
  server->pid_ = pid;
  server->stdout_fd_ = fds[0];

  // Read stdout until the "listening on HOST:PORT" line or EOF; an earlier
  // "metrics on HOST:PORT" line gives the metrics port.
  std::string out;
  const absl::Time deadline = absl::Now() + startup_timeout;
  auto port_of = [](absl::string_view line, int* port) {
    const size_t colon = line.rfind(':');
    return colon != absl::string_view::npos &&
           absl::SimpleAtoi(line.substr(colon + 1), port);
  };
  while (true) {
    const size_t newline = out.find('\n');
    if (newline != std::string::npos) {
      const std::string line = out.substr(0, newline);
      out.erase(0, newline + 1);
      if (line.find("metrics on") != std::string::npos) {
        port_of(line, &server->metrics_port_);
        continue;
      }
      if (line.find("listening on") == std::string::npos ||
          !port_of(line, &server->port_)) {
        return absl::InternalError(absl::StrCat("unexpected output: ", line));
      }
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int wait_ms =
        static_cast<int>(absl::ToInt64Milliseconds(deadline - absl::Now()));
    if (wait_ms <= 0 || poll(&p, 1, wait_ms) <= 0) {
      return absl::DeadlineExceededError(absl::StrCat(
          "kplan-server did not report its port; log:\n", server->Log()));
    }
    char buf[256];
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n <= 0) {
      return absl::UnavailableError(
          absl::StrCat("kplan-server exited at start; log:\n", server->Log()));
    }
    out.append(buf, n);
  }
  server->address_ = absl::StrCat("127.0.0.1:", server->port_);
  return server;
}

int ServerProcess::Stop(int signal) {
  if (pid_ > 0 && exit_status_ < 0) {
    kill(pid_, signal);
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    exit_status_ =
        WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    // In sanitizer builds the server is instrumented too; a report it made
    // (during the test or, for leaks, at exit) fails the test that ran it,
    // whatever the test expected of the exit status.
    const std::string log = Log();
    if (exit_status_ == kSanitizerExitCode || HasSanitizerReport(log)) {
      ADD_FAILURE() << "kplan-server (pid " << pid_
                    << ") made a sanitizer report, exit status " << exit_status_
                    << "; log:\n"
                    << log;
    }
  }
  return exit_status_;
}

ServerProcess::~ServerProcess() {
  Stop(SIGTERM);
  if (stdout_fd_ >= 0) close(stdout_fd_);
  std::error_code ec;
  if (!log_path_.empty()) std::filesystem::remove(log_path_, ec);
}

std::string ServerProcess::Log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace kplan::testing
