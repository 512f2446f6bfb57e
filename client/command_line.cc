#include "client/command_line.h"

#include <algorithm>
#include <map>

#include "absl/flags/commandlineflag.h"
#include "absl/flags/internal/program_name.h"
#include "absl/flags/internal/usage.h"
#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"

namespace kplan::client {
namespace {

std::map<std::string, std::string, std::less<>>& Given() {
  static auto* given = new std::map<std::string, std::string, std::less<>>();
  return *given;
}

// What a value of `flag` looks like, for messages.
std::string Expected(const absl::CommandLineFlag& flag) {
  if (flag.IsOfType<bool>()) return "true or false";
  if (flag.IsOfType<int>() || flag.IsOfType<int64_t>() ||
      flag.IsOfType<std::optional<int>>() ||
      flag.IsOfType<std::optional<int64_t>>()) {
    return "an integer";
  }
  if (flag.IsOfType<double>() || flag.IsOfType<std::optional<double>>()) {
    return "a number";
  }
  if (flag.IsOfType<absl::Duration>()) return "a duration such as 10s";
  return "a valid value";
}

std::string Quoted(absl::string_view text) {
  return absl::StrCat("\"", absl::CHexEscape(text), "\"");
}

}  // namespace

absl::StatusOr<std::vector<std::string>> ParseCommandLine(int argc,
                                                          char** argv) {
  if (argc > 0) absl::flags_internal::SetProgramInvocationName(argv[0]);
  std::vector<std::string> positional;
  std::vector<std::string> errors;
  for (int i = 1; i < argc; ++i) {
    const absl::string_view arg = argv[i];
    if (arg == "--") {
      positional.insert(positional.end(), argv + i + 1, argv + argc);
      break;
    }
    if (arg.size() < 2 || arg[0] != '-') {
      positional.emplace_back(arg);
      continue;
    }
    absl::string_view body = arg.substr(absl::StartsWith(arg, "--") ? 2 : 1);
    const size_t eq = body.find('=');
    const absl::string_view name = body.substr(0, eq);
    std::optional<absl::string_view> value;
    if (eq != absl::string_view::npos) value = body.substr(eq + 1);
    if (name.empty()) {
      errors.push_back(absl::StrCat("malformed flag ", Quoted(arg)));
      continue;
    }
    absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
    bool negated = false;
    if (flag == nullptr && absl::StartsWith(name, "no")) {
      flag = absl::FindCommandLineFlag(name.substr(2));
      negated = flag != nullptr;
    }
    if (flag == nullptr) {
      if (!absl::flags_internal::DeduceUsageFlags(name, value.value_or(""))) {
        errors.push_back(absl::StrCat("unknown flag --", absl::CHexEscape(name),
                                      " (kplan --helpfull lists every flag)"));
      }
      continue;
    }
    const std::string flag_name(flag->Name());
    std::string text;
    if (flag->IsOfType<bool>()) {
      if (negated && value.has_value()) {
        errors.push_back(absl::StrCat("--no", flag_name,
                                      " takes no value, got ", Quoted(*value)));
        continue;
      }
      text = negated ? "false" : std::string(value.value_or("true"));
    } else {
      if (negated) {
        errors.push_back(absl::StrCat("unknown flag --", name, " (--",
                                      flag_name, " is not a boolean)"));
        continue;
      }
      if (!value.has_value()) {
        if (i + 1 >= argc) {
          errors.push_back(absl::StrCat("--", flag_name, " needs a value (",
                                        Expected(*flag), ")"));
          continue;
        }
        value = argv[++i];
      }
      text = std::string(*value);
    }
    if (text.empty()) {
      errors.push_back(absl::StrCat("--", flag_name, " must be ",
                                    Expected(*flag), ", got an empty value"));
      continue;
    }
    std::string error;
    if (!flag->ParseFrom(text, &error)) {
      errors.push_back(absl::StrCat("--", flag_name, " must be ",
                                    Expected(*flag), ", got ", Quoted(text)));
      continue;
    }
    Given()[flag_name] = text;
  }
  if (!errors.empty()) {
    return absl::InvalidArgumentError(absl::StrJoin(errors, "; "));
  }
  return positional;
}

std::string GivenText(absl::string_view name) {
  const auto it = Given().find(name);
  if (it != Given().end()) return it->second;
  const absl::CommandLineFlag* flag = absl::FindCommandLineFlag(name);
  return flag == nullptr ? std::string() : flag->CurrentValue();
}

std::vector<std::string> GivenFlags() {
  std::vector<std::string> names;
  for (const auto& [name, text] : Given()) names.push_back(name);
  return names;
}

absl::Status CheckFlagsApply(absl::string_view subcommand,
                             const std::vector<absl::string_view>& common,
                             const std::vector<absl::string_view>& accepted) {
  for (const auto& [name, text] : Given()) {
    if (std::find(common.begin(), common.end(), name) != common.end() ||
        std::find(accepted.begin(), accepted.end(), name) != accepted.end()) {
      continue;
    }
    return absl::InvalidArgumentError(absl::StrCat(
        "--", name, " does not apply to kplan ", subcommand,
        " (it would be ignored; the flags' help says which subcommands take "
        "them)"));
  }
  return absl::OkStatus();
}

absl::Status FlagError(absl::string_view name, absl::string_view rule) {
  return absl::InvalidArgumentError(
      absl::StrCat("--", name, " must be ", rule, ", got ",
                   absl::CHexEscape(GivenText(name))));
}

}  // namespace kplan::client
