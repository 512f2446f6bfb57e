// kplan's command line on CLI11: subcommands declared once, each with its
// own flags bound to fields of its own struct, and help, --helpfull and
// --version generated from those declarations. Flags may come before or
// after the subcommand. Every value is checked against the rule declared
// with its flag and every problem is reported at once, each naming the flag
// and the text given; any problem is bad usage (exit status 2) and no
// subcommand runs.
#ifndef KPLAN_CLIENT_COMMAND_LINE_H_
#define KPLAN_CLIENT_COMMAND_LINE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace kplan::client {

// The flags every subcommand takes, as parsed; the subcommand's body gets
// them to open its channel and set its deadlines (client/channel.h).
struct CommonFlags {
  std::string server;  // default: $KPLAN_SERVER if set, else localhost:50051
  int timeout_ms = 30000;
  std::string format = "text";  // text, jsonl or json (= jsonl)
  std::string tls_ca_file, tls_cert_file, tls_key_file, tls_server_name;
};

// The address --server takes when not given: $KPLAN_SERVER when set and
// not empty, else localhost:50051.
std::string DefaultServer();

// One flag as declared: how its text becomes a value, or the error naming
// the flag and the text.
struct FlagSpec;

// A subcommand: its flags (in help order, under the current group) and the
// function that runs it with the common flags and the positional arguments.
class Command {
 public:
  using Runner = std::function<int(const CommonFlags& common,
                                   const std::vector<std::string>& args)>;

  // The flags that follow are listed under `title` in help.
  Command& Group(std::string title);

  // Text flags: any non-empty text.
  void Text(const std::string& name, std::string* out, const std::string& help);
  // One of `choices` (written `rule` in messages, e.g. "paper or exact").
  void Choice(const std::string& name, std::string* out,
              std::vector<std::string> choices, const std::string& rule,
              const std::string& help);
  // Integers >= min; an optional stays empty when the flag is not given.
  void Integer(const std::string& name, int* out, int64_t min,
               const std::string& help);
  void Integer(const std::string& name, std::optional<int>* out, int64_t min,
               const std::string& help);
  void Integer(const std::string& name, std::optional<int64_t>* out,
               int64_t min, const std::string& help);
  // Finite numbers >= min.
  void Number(const std::string& name, double* out, double min,
              const std::string& help);
  void Number(const std::string& name, std::optional<double>* out, double min,
              const std::string& help);
  // A finite duration > 0 such as 10s, 1.5m, 500ms.
  void Duration(const std::string& name, absl::Duration* out,
                const std::string& help);
  // --name, --name=true|false, --noname.
  void Bool(const std::string& name, bool* out, const std::string& help);
  // The positional arguments, shown as `name` in the usage line.
  void Args(const std::string& name, const std::string& help);

  // Makes `run` the subcommand's body, called with a struct of the
  // subcommand's flags, which is returned (the flags declared with it write
  // into it as they are parsed), the common flags and the positional
  // arguments.
  template <typename Flags>
  Flags* Runs(int (*run)(const Flags&, const CommonFlags&,
                         const std::vector<std::string>&)) {
    auto flags = std::make_shared<Flags>();
    run_ = [run, raw = flags.get()](const CommonFlags& common,
                                    const std::vector<std::string>& args) {
      return run(*raw, common, args);
    };
    owned_ = std::move(flags);
    return static_cast<Flags*>(owned_.get());
  }
  // The same for a subcommand with no flags of its own.
  void Runs(Runner run) { run_ = std::move(run); }

  const std::string& name() const { return name_; }

 private:
  friend class CommandLine;
  Command(class CommandLine* line, CLI::App* app, std::string name);
  void Add(std::shared_ptr<FlagSpec> spec, const std::string& help);

  class CommandLine* line_;
  CLI::App* app_;
  std::string name_;
  Runner run_;
  std::string group_;
  CLI::Option* args_ = nullptr;  // the positional arguments
  std::map<std::string, std::shared_ptr<FlagSpec>> flags_;  // by name
  std::shared_ptr<void> owned_;
};

// The program: its subcommands, help text and version.
class CommandLine {
 public:
  // `footer` ends `PROGRAM --help` (e.g. exit statuses and output formats).
  CommandLine(std::string program, std::string version, std::string description,
              std::string footer);
  ~CommandLine();

  // Declares a subcommand (with the common flags); give the Command
  // returned its body (Runs) and flags.
  Command& Add(const std::string& name, const std::string& description);

  // What Parse found: the subcommand, the common flags and the positional
  // arguments, or that help or the version was printed (on stdout).
  struct Parsed {
    const Command* command = nullptr;
    CommonFlags common;
    std::vector<std::string> args;
    bool printed = false;
  };
  // Parses argv[1..] into the flags' structs (once per CommandLine).
  // INVALID_ARGUMENT lists every problem, "; "-separated, each naming the
  // flag and the text given.
  absl::StatusOr<Parsed> Parse(int argc, char** argv);

  // Parses argv and runs the subcommand; the process exit status. --help,
  // SUBCOMMAND --help, --helpfull and --version print on stdout and return
  // 0; any usage problem is reported (in --format jsonl as one CliError
  // line) and returns 2.
  int Run(int argc, char** argv);

  // Called after a successful parse, before the subcommand runs.
  void BeforeRun(std::function<void(const CommonFlags&)> hook) {
    before_run_ = std::move(hook);
  }

 private:
  friend class Command;
  // A flag's option in a subcommand, or its copy in the program.
  struct Binding {
    std::string name;
    bool negated = false;            // --noNAME
    std::shared_ptr<FlagSpec> spec;  // null for the program's copies
  };
  // The program's copy of a flag, so that it may also be given before the
  // subcommand: hidden from help unless it is a common flag.
  void AddEarly(const FlagSpec& spec, const std::string& help);
  void AddCommonFlags(Command& command);
  // Sets the flags given, in order; the problems found.
  std::vector<std::string> Apply(const Command* command);
  std::string Unknown(absl::string_view arg, const Command* command) const;

  std::unique_ptr<CLI::App> app_;
  std::string program_;
  std::vector<std::unique_ptr<Command>> commands_;
  std::set<std::string> early_;            // names of the program's copies
  std::set<std::string> early_negatable_;  // the booleans among them
  std::map<const CLI::Option*, Binding> bindings_;
  bool adding_common_ = false;
  std::vector<CLI::Option*> common_options_;  // in the subcommands
  CommonFlags common_;
  std::function<void(const CommonFlags&)> before_run_;
};

// The text given for flag `name` on the command line (its last occurrence),
// or "" if it was not given.
std::string GivenText(absl::string_view name);

// INVALID_ARGUMENT "--NAME must be RULE, got TEXT" with the text as given.
absl::Status FlagError(absl::string_view name, absl::string_view rule);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_COMMAND_LINE_H_
