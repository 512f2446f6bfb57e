#include "client/command_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <type_traits>
#include <utility>

#include "CLI/CLI.hpp"
#include "absl/strings/ascii.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "client/output.h"

namespace kplan::client {

// `set` stores the value of `text` or returns the message naming the flag
// and the text; `bool_out` is set for boolean flags only.
struct FlagSpec {
  std::string name;
  std::string label;  // the value's kind in help: INT, NUMBER, TEXT, ...
  std::function<std::optional<std::string>(const std::string& text)> set;
  bool* bool_out = nullptr;
};

namespace {

constexpr char kDefaultServer[] = "localhost:50051";

std::map<std::string, std::string, std::less<>>& Given() {
  static auto* given = new std::map<std::string, std::string, std::less<>>();
  return *given;
}

std::string Quoted(absl::string_view text) {
  return absl::StrCat("\"", absl::CHexEscape(text), "\"");
}

// "--NAME must be KIND, got "TEXT"" for text that is not a KIND at all.
std::string NotA(absl::string_view name, absl::string_view kind,
                 absl::string_view text) {
  return absl::StrCat("--", name, " must be ", kind, ", got ",
                      text.empty() ? "an empty value" : Quoted(text));
}

// "--NAME must be RULE, got TEXT" for a value that parses but breaks the
// rule: the text as given, so that -05 stays -05.
std::string Breaks(absl::string_view name, absl::string_view rule,
                   absl::string_view text) {
  return absl::StrCat("--", name, " must be ", rule, ", got ",
                      text.empty() ? "an empty value" : absl::CHexEscape(text));
}

// Help texts start at this column and are wrapped to end by column 79.
constexpr int kHelpColumn = 30;

std::string Wrapped(absl::string_view text) {
  constexpr size_t kWidth = 79 - kHelpColumn;
  std::string out;
  size_t line = 0;
  for (absl::string_view word : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    if (line > 0 && line + 1 + word.size() > kWidth) {
      out += '\n';
      line = 0;
    } else if (line > 0) {
      out += ' ';
      ++line;
    }
    absl::StrAppend(&out, word);
    line += word.size();
  }
  return out;
}

template <typename T>
std::shared_ptr<FlagSpec> IntegerSpec(const std::string& name, T* out,
                                      int64_t min) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->label = "INT";
  spec->set = [name, out,
               min](const std::string& text) -> std::optional<std::string> {
    using Value = std::conditional_t<std::is_same_v<T, int> ||
                                         std::is_same_v<T, std::optional<int>>,
                                     int, int64_t>;
    Value value;
    if (!absl::SimpleAtoi(text, &value)) return NotA(name, "an integer", text);
    if (value < min) return Breaks(name, absl::StrCat(">= ", min), text);
    *out = value;
    return std::nullopt;
  };
  return spec;
}

template <typename T>
std::shared_ptr<FlagSpec> NumberSpec(const std::string& name, T* out,
                                     double min) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->label = "NUMBER";
  spec->set = [name, out,
               min](const std::string& text) -> std::optional<std::string> {
    double value;
    if (!absl::SimpleAtod(text, &value)) return NotA(name, "a number", text);
    if (!std::isfinite(value) || value < min) {
      return Breaks(name, absl::StrCat("finite and >= ", min), text);
    }
    *out = value;
    return std::nullopt;
  };
  return spec;
}

std::optional<bool> ParseBool(const std::string& text) {
  const std::string lower = absl::AsciiStrToLower(text);
  for (const char* yes : {"true", "1", "t", "yes", "y"}) {
    if (lower == yes) return true;
  }
  for (const char* no : {"false", "0", "f", "no", "n"}) {
    if (lower == no) return false;
  }
  return std::nullopt;
}

}  // namespace

std::string DefaultServer() {
  const char* env = std::getenv("KPLAN_SERVER");
  return env != nullptr && env[0] != '\0' ? env : kDefaultServer;
}

std::string GivenText(absl::string_view name) {
  const auto it = Given().find(name);
  return it == Given().end() ? std::string() : it->second;
}

absl::Status FlagError(absl::string_view name, absl::string_view rule) {
  return absl::InvalidArgumentError(Breaks(name, rule, GivenText(name)));
}

Command::Command(CommandLine* line, CLI::App* app, std::string name)
    : line_(line), app_(app), name_(std::move(name)) {}

Command& Command::Group(std::string title) {
  group_ = std::move(title);
  return *this;
}

void Command::Add(std::shared_ptr<FlagSpec> spec, const std::string& help) {
  const std::string flag = "--" + spec->name;
  CLI::Option* option;
  if (spec->bool_out != nullptr) {
    const std::string wrapped = Wrapped(help);
    option = app_->add_flag(flag, wrapped);
    // --noNAME is an option of its own, hidden, so that a value given to
    // it is refused rather than read as "not VALUE".
    CLI::Option* negated = app_->add_flag("--no" + spec->name);
    negated->group("")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    line_->bindings_[negated] = {spec->name, true, spec};
  } else {
    // A missing value is an empty one ("--k=", or "--k" before another
    // flag or at the end): refused by the flag's rule, where a required
    // value would take the next flag as the value.
    const std::string wrapped = Wrapped(help);
    option = app_->add_option(flag, wrapped)->expected(0, 1);
    option->option_text(spec->label);
  }
  option->group(group_.empty() ? "Flags" : group_);
  if (line_->adding_common_) line_->common_options_.push_back(option);
  // Every occurrence is kept and checked; the last one wins.
  option->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  line_->bindings_[option] = {spec->name, false, spec};
  line_->AddEarly(*spec, help);
  flags_[spec->name] = std::move(spec);
}

void Command::Text(const std::string& name, std::string* out,
                   const std::string& help) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->label = "TEXT";
  spec->set = [name,
               out](const std::string& text) -> std::optional<std::string> {
    if (text.empty()) return absl::StrCat("--", name, " needs a value");
    *out = text;
    return std::nullopt;
  };
  Add(std::move(spec), help);
}

void Command::Choice(const std::string& name, std::string* out,
                     std::vector<std::string> choices, const std::string& rule,
                     const std::string& help) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->label = absl::StrCat("{", absl::StrJoin(choices, ","), "}");
  spec->set = [name, out, choices,
               rule](const std::string& text) -> std::optional<std::string> {
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) {
      return Breaks(name, rule, text);
    }
    *out = text;
    return std::nullopt;
  };
  Add(std::move(spec), help);
}

void Command::Integer(const std::string& name, int* out, int64_t min,
                      const std::string& help) {
  Add(IntegerSpec(name, out, min), help);
}
void Command::Integer(const std::string& name, std::optional<int>* out,
                      int64_t min, const std::string& help) {
  Add(IntegerSpec(name, out, min), help);
}
void Command::Integer(const std::string& name, std::optional<int64_t>* out,
                      int64_t min, const std::string& help) {
  Add(IntegerSpec(name, out, min), help);
}
void Command::Number(const std::string& name, double* out, double min,
                     const std::string& help) {
  Add(NumberSpec(name, out, min), help);
}
void Command::Number(const std::string& name, std::optional<double>* out,
                     double min, const std::string& help) {
  Add(NumberSpec(name, out, min), help);
}

void Command::Duration(const std::string& name, absl::Duration* out,
                       const std::string& help) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->label = "DURATION";
  spec->set = [name,
               out](const std::string& text) -> std::optional<std::string> {
    absl::Duration value;
    if (!absl::ParseDuration(text, &value)) {
      return NotA(name, "a duration such as 10s", text);
    }
    if (value <= absl::ZeroDuration() || value == absl::InfiniteDuration()) {
      return Breaks(name, "finite and > 0", text);
    }
    *out = value;
    return std::nullopt;
  };
  Add(std::move(spec), help);
}

void Command::Bool(const std::string& name, bool* out,
                   const std::string& help) {
  auto spec = std::make_shared<FlagSpec>();
  spec->name = name;
  spec->bool_out = out;
  spec->set = [name,
               out](const std::string& text) -> std::optional<std::string> {
    const std::optional<bool> value = ParseBool(text);
    if (!value.has_value()) return NotA(name, "true or false", text);
    *out = *value;
    return std::nullopt;
  };
  Add(std::move(spec), help);
}

void Command::Args(const std::string& name, const std::string& help) {
  app_->remove_option(args_);
  const std::string wrapped = Wrapped(help);
  args_ = app_->add_option(name, wrapped);
  args_->expected(0, CLI::detail::expected_max_vector_size)
      ->allow_extra_args()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

CommandLine::CommandLine(std::string program, std::string version,
                         std::string description, std::string footer)
    : app_(std::make_unique<CLI::App>(std::move(description), program)),
      program_(std::move(program)) {
  app_->allow_extras();
  app_->require_subcommand(0, 1);
  app_->set_help_flag("-h,--help",
                      Wrapped("Print this help (SUBCOMMAND --help: the "
                              "subcommand's flags) and exit"));
  // Before the subcommands are added: each inherits it.
  app_->set_help_all_flag("--helpfull",
                          Wrapped("Print every subcommand's flags and exit"));
  app_->set_version_flag("--version", program_ + " " + version,
                         Wrapped("Print the version and exit"));
  app_->footer(std::move(footer));
  app_->get_formatter()->column_width(kHelpColumn);
  common_.server = DefaultServer();
}

CommandLine::~CommandLine() = default;

Command& CommandLine::Add(const std::string& name,
                          const std::string& description) {
  CLI::App* sub = app_->add_subcommand(name, Wrapped(description));
  sub->allow_extras();
  sub->footer("");  // the program's is about every subcommand
  commands_.push_back(std::unique_ptr<Command>(new Command(this, sub, name)));
  Command& command = *commands_.back();
  // Positional arguments, also those after "--", are the subcommand's (a
  // subcommand that takes none says so): hidden until Args names them.
  command.args_ = sub->add_option("args")
                      ->expected(0, CLI::detail::expected_max_vector_size)
                      ->allow_extra_args()
                      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
                      ->group("");
  AddCommonFlags(command);
  command.Group("");
  return command;
}

void CommandLine::AddCommonFlags(Command& command) {
  adding_common_ = true;
  command.Group("Common flags");
  command.Text("server", &common_.server,
               "kplan-server address HOST:PORT (default: $KPLAN_SERVER if "
               "set, else localhost:50051)");
  command.Integer("timeout_ms", &common_.timeout_ms, 1,
                  "Deadline of each RPC, in milliseconds (default 30000)");
  // Its own rule: the value decides how every other error is printed.
  auto format = std::make_shared<FlagSpec>();
  format->name = "format";
  format->label = "{text,jsonl}";
  format->set = [this](const std::string& text) -> std::optional<std::string> {
    if (text != "text" && text != "jsonl" && text != "json") {
      return absl::StrCat("--format must be text or jsonl, got ", Quoted(text));
    }
    common_.format = text;
    return std::nullopt;
  };
  command.Add(std::move(format),
              "Output: text (for people, the default) or jsonl (one protobuf "
              "JSON message per line; json is a synonym)");
  command.Text(
      "tls_ca_file", &common_.tls_ca_file,
      "PEM CA certificates to verify the server with; turns TLS on (any "
      "--tls_* flag does; without this one, the system's roots)");
  command.Text("tls_cert_file", &common_.tls_cert_file,
               "PEM client certificate chain, for servers that require one "
               "(mutual TLS); with --tls_key_file");
  command.Text("tls_key_file", &common_.tls_key_file,
               "PEM private key of --tls_cert_file (unencrypted)");
  command.Text("tls_server_name", &common_.tls_server_name,
               "Name to check the server's certificate against instead of "
               "the host of --server (e.g. when connecting by IP address)");
  adding_common_ = false;
}

void CommandLine::AddEarly(const FlagSpec& spec, const std::string& help) {
  if (!early_.insert(spec.name).second) return;
  const std::string flag = "--" + spec.name;
  CLI::Option* option;
  if (spec.bool_out != nullptr) {
    option = app_->add_flag(flag);
    CLI::Option* negated = app_->add_flag("--no" + spec.name);
    negated->group("")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    bindings_[negated] = {spec.name, true, nullptr};
    early_negatable_.insert(spec.name);
  } else {
    const std::string wrapped = adding_common_ ? Wrapped(help) : "";
    option = app_->add_option(flag, wrapped)->expected(0, 1);
    option->option_text(spec.label);
  }
  // `kplan --help` lists the common flags; the others are listed by their
  // subcommands' help.
  option->group(adding_common_ ? "Common flags (also after the subcommand)"
                               : "");
  option->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  bindings_[option] = {spec.name, false, nullptr};
}

std::string CommandLine::Unknown(absl::string_view arg,
                                 const Command* command) const {
  const absl::string_view name = arg.substr(0, arg.find('='));
  const size_t dashes = std::min(name.find_first_not_of('-'), name.size());
  const absl::string_view bare = name.substr(dashes);
  const std::string where = command == nullptr
                                ? program_
                                : absl::StrCat(program_, " ", command->name_);
  // A flag of another subcommand (--noNAME too, for a boolean NAME).
  const bool known = early_.contains(std::string(bare)) ||
                     (absl::StartsWith(bare, "no") &&
                      early_negatable_.contains(std::string(bare.substr(2))));
  if (absl::StartsWith(name, "--") && known) {
    return absl::StrCat(name, " does not apply to ", where, " (", where,
                        " --help lists its flags)");
  }
  std::string hint = absl::StrCat(where, " --help lists its flags");
  if (!absl::StartsWith(name, "--") && early_.contains(std::string(bare))) {
    hint = absl::StrCat("flags take two dashes: --", bare);
  }
  return absl::StrCat("unknown flag ", absl::CHexEscape(name), " (", hint, ")");
}

std::vector<std::string> CommandLine::Apply(const Command* command) {
  std::vector<std::string> errors;
  // The program's copies come first: they were given before the
  // subcommand. --format before the others: it decides how errors print.
  std::vector<const CLI::Option*> order(app_->parse_order().begin(),
                                        app_->parse_order().end());
  if (command != nullptr) {
    order.insert(order.end(), command->app_->parse_order().begin(),
                 command->app_->parse_order().end());
  }
  for (const bool format_pass : {true, false}) {
    std::map<const CLI::Option*, size_t> cursor;
    for (const CLI::Option* option : order) {
      const size_t index = cursor[option]++;
      const auto it = bindings_.find(option);
      if (it == bindings_.end()) continue;  // positional arguments
      const Binding& binding = it->second;
      if ((binding.name == "format") != format_pass) continue;
      std::shared_ptr<FlagSpec> spec = binding.spec;
      if (spec == nullptr) {  // given before the subcommand
        if (command == nullptr) {
          // No subcommand to say what applies: only --format is read.
          if (!format_pass) continue;
          spec = commands_.front()->flags_.at("format");
        } else if (const auto f = command->flags_.find(binding.name);
                   f != command->flags_.end()) {
          spec = f->second;
        } else {
          errors.push_back(Unknown("--" + binding.name, command));
          continue;
        }
      }
      const std::string& text = option->results()[index];
      if (binding.negated) {
        // Flags keep "true" for a bare --noNAME (and for --noNAME=true).
        if (text != "true") {
          errors.push_back(absl::StrCat("--no", binding.name,
                                        " takes no value, got ", Quoted(text)));
          continue;
        }
        *spec->bool_out = false;
        Given()[binding.name] = "false";
        continue;
      }
      Given()[binding.name] = text;
      if (std::optional<std::string> error = spec->set(text)) {
        errors.push_back(*std::move(error));
      }
    }
  }
  return errors;
}

absl::StatusOr<CommandLine::Parsed> CommandLine::Parse(int argc, char** argv) {
  Parsed parsed;
  std::vector<std::string> errors;
  // "--" ends the flags: what follows is the subcommand's arguments as
  // they are (CLI11 would hand them back to the program when the
  // subcommand's positional arguments are optional).
  std::vector<std::string> flags(argv + std::min(argc, 1), argv + argc);
  std::vector<std::string> after_dashes;
  if (auto dashes = std::find(flags.begin(), flags.end(), "--");
      dashes != flags.end()) {
    after_dashes.assign(dashes + 1, flags.end());
    flags.erase(dashes, flags.end());
  }
  std::reverse(flags.begin(), flags.end());  // CLI11 parses from the back
  try {
    app_->parse(flags);
  } catch (const CLI::CallForHelp&) {
    std::cout << app_->help();  // the subcommand's, if one was given
    parsed.printed = true;
    return parsed;
  } catch (const CLI::CallForAllHelp&) {
    // The common flags once, with the program's, not under every
    // subcommand.
    for (CLI::Option* option : common_options_) option->group("");
    std::cout << app_->get_formatter()->make_help(app_.get(), program_,
                                                  CLI::AppFormatMode::All);
    parsed.printed = true;
    return parsed;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    parsed.printed = true;
    return parsed;
  } catch (const CLI::ParseError& e) {
    errors.push_back(e.what());
  }
  const Command* command = nullptr;
  for (const CLI::App* sub : app_->get_subcommands()) {
    for (const auto& c : commands_) {
      if (c->app_ == sub) command = c.get();
    }
  }
  std::vector<std::string> found = Apply(command);
  errors.insert(errors.end(), found.begin(), found.end());
  SetJsonl(common_.format != "text");
  std::vector<std::string> stray;  // positionals before the subcommand
  for (const std::string& arg : app_->remaining()) {
    if (arg.size() > 1 && arg[0] == '-') {
      errors.push_back(Unknown(arg, command));
    } else {
      stray.push_back(arg);
    }
  }
  if (command != nullptr) {
    parsed.command = command;
    parsed.common = common_;
    for (const CLI::Option* option : command->app_->get_options()) {
      if (option->get_positional()) {
        parsed.args.insert(parsed.args.end(), option->results().begin(),
                           option->results().end());
      }
    }
    for (const std::string& arg : command->app_->remaining()) {
      if (arg.size() > 1 && arg[0] == '-') {
        errors.push_back(Unknown(arg, command));
      } else {
        parsed.args.push_back(arg);
      }
    }
    parsed.args.insert(parsed.args.end(), after_dashes.begin(),
                       after_dashes.end());
    for (const std::string& arg : stray) {
      errors.push_back(absl::StrCat("unexpected argument ", Quoted(arg),
                                    " before the subcommand ", command->name_));
    }
  } else if (!stray.empty() || !after_dashes.empty()) {
    const std::string& first = stray.empty() ? after_dashes[0] : stray[0];
    errors.push_back(absl::StrCat("unknown subcommand ", Quoted(first),
                                  "; run ", program_, " --help"));
  } else if (errors.empty()) {
    errors.push_back(absl::StrCat("no subcommand: ", program_,
                                  " SUBCOMMAND [flags] [args]; run ", program_,
                                  " --help"));
  }
  if (!errors.empty()) {
    return absl::InvalidArgumentError(absl::StrJoin(errors, "; "));
  }
  return parsed;
}

int CommandLine::Run(int argc, char** argv) {
  absl::StatusOr<Parsed> parsed = Parse(argc, argv);
  if (!parsed.ok()) return UsageError(std::string(parsed.status().message()));
  if (parsed->printed) return kExitOk;
  if (before_run_) before_run_(parsed->common);
  return parsed->command->run_(parsed->common, parsed->args);
}

}  // namespace kplan::client
