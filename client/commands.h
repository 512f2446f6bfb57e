// The kplan subcommands. Each takes the positional arguments after the
// subcommand name and returns the process exit code.
#ifndef KPLAN_CLIENT_COMMANDS_H_
#define KPLAN_CLIENT_COMMANDS_H_

#include <string>
#include <vector>

namespace kplan::client {

int RunComplexity(const std::vector<std::string>& args);
int RunTables(const std::vector<std::string>& args);
int RunHealth(const std::vector<std::string>& args);
int RunSolve(const std::vector<std::string>& args);
int RunCops(const std::vector<std::string>& args);
int RunPlan(const std::vector<std::string>& args);
int RunScap(const std::vector<std::string>& args);
int RunLoadtest(const std::vector<std::string>& args);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_COMMANDS_H_
