// Runs the kplan CLI binary (KPLAN_CLI_BINARY), or another one, as a child
// process for the CLI tests, capturing its exit status, stdout and stderr.
#ifndef KPLAN_TESTS_SERVER_CLI_RUN_H_
#define KPLAN_TESTS_SERVER_CLI_RUN_H_

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"

extern char** environ;

namespace kplan::testing {

struct CliResult {
  int exit_code;
  std::string out, err;
};

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Unique temp file stem: ctest runs a file's tests in parallel processes.
inline std::string CliTempBase() {
  static int counter = 0;
  return absl::StrCat(::testing::TempDir(), "/kplan-cli-", ::getpid(), "-",
                      counter++);
}

// Runs `binary` with `args` (shell-quoted by the caller) and `stdin_text`
// on standard input.
inline CliResult RunShell(const std::string& binary, const std::string& args,
                          const std::string& stdin_text = "") {
  const std::string base = CliTempBase();
  const std::string in = base + ".in", out = base + ".out", err = base + ".err";
  std::ofstream(in) << stdin_text;
  const std::string cmd =
      absl::StrCat(binary, " ", args, " <", in, " >", out, " 2>", err);
  const int status = std::system(cmd.c_str());
  CliResult result{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out),
                   Slurp(err)};
  for (const std::string& f : {in, out, err}) std::remove(f.c_str());
  return result;
}

// The kplan CLI (KPLAN_CLI_BINARY).
inline CliResult RunCliShell(const std::string& args,
                             const std::string& stdin_text = "") {
  return RunShell(KPLAN_CLI_BINARY, args, stdin_text);
}

// No shell: every argument is passed as is; stdin is empty.
inline CliResult RunCli(const std::vector<std::string>& args) {
  const std::string base = CliTempBase();
  const std::string out = base + ".out", err = base + ".err";
  std::vector<std::string> owned = {KPLAN_CLI_BINARY};
  owned.insert(owned.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : owned) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = -1;
  const int spawned =
      posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  CliResult result{-1, "", ""};
  if (spawned != 0) {
    ADD_FAILURE() << "cannot start " << argv[0] << ": " << spawned;
    return result;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = Slurp(out);
  result.err = Slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return result;
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SERVER_CLI_RUN_H_
