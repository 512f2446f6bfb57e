// kplan tables: the server's CTM tables, one per line (text), or the
// ListTablesResponse (jsonl).
#include <cstdio>

#include "client/channel.h"
#include "client/commands.h"
#include "client/output.h"
#include "kplan/v1/planner.grpc.pb.h"

namespace kplan::client {
namespace {

int RunTables(const CommonFlags& common, const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("tables takes no arguments");
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  v1::ListTablesResponse response;
  grpc::Status status =
      stub->ListTables(&context, v1::ListTablesRequest(), &response);
  if (!status.ok()) return ReportError(status);
  if (Jsonl()) return PrintJsonLine(response) ? kExitOk : kExitFailure;
  std::printf("%-20s %8s %10s %10s  %s\n", "NAME", "ALPHABET", "MAX_LENGTH",
              "ROWS", "PROVENANCE");
  for (const v1::TableInfo& t : response.tables()) {
    const v1::TableProvenance& p = t.provenance();
    std::string provenance = p.method();
    if (p.states() > 0) {
      provenance += " (" + std::to_string(p.states()) + "," +
                    std::to_string(p.symbols()) + ") machines";
    }
    if (p.samples() > 0)
      provenance += ", " + std::to_string(p.samples()) + " run";
    if (p.step_limit() > 0) {
      provenance += ", step limit " + std::to_string(p.step_limit());
    }
    std::printf("%-20s %8d %10d %10llu  %s\n", t.name().c_str(), t.alphabet(),
                t.max_length(), static_cast<unsigned long long>(t.rows()),
                provenance.c_str());
  }
  return kExitOk;
}

}  // namespace

void AddTablesCommand(CommandLine& line) {
  line.Add("tables", "List the server's CTM tables").Runs(RunTables);
}

}  // namespace kplan::client
