// The kplan subcommands. Each Add*Command declares one subcommand on the
// command line: its description, its flags and the function that runs it
// (which returns the process exit status).
#ifndef KPLAN_CLIENT_COMMANDS_H_
#define KPLAN_CLIENT_COMMANDS_H_

#include "client/command_line.h"

namespace kplan::client {

void AddComplexityCommand(CommandLine& line);
void AddTablesCommand(CommandLine& line);
void AddInfoCommand(CommandLine& line);
void AddHealthCommand(CommandLine& line);
void AddSolveCommand(CommandLine& line);
void AddCopsCommand(CommandLine& line);
void AddPlanCommand(CommandLine& line);
void AddScapCommand(CommandLine& line);
void AddLoadtestCommand(CommandLine& line);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_COMMANDS_H_
