// kplan info: the server's GetServerInfo, its version, tables and limits
// (text), or the GetServerInfoResponse (jsonl).
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/output.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "kplan/v1/planner.grpc.pb.h"

namespace kplan::client {
namespace {

// One line per field of `message`, by reflection: a limit the server adds
// is shown without a change here.
void PrintFields(const google::protobuf::Message& message) {
  const google::protobuf::Descriptor* descriptor = message.GetDescriptor();
  const google::protobuf::Reflection* reflection = message.GetReflection();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* field = descriptor->field(i);
    if (field->is_repeated()) continue;
    std::string value;
    switch (field->cpp_type()) {
      case google::protobuf::FieldDescriptor::CPPTYPE_INT32:
        value = absl::StrCat(reflection->GetInt32(message, field));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_INT64:
        value = absl::StrCat(reflection->GetInt64(message, field));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_UINT32:
        value = absl::StrCat(reflection->GetUInt32(message, field));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_UINT64:
        value = absl::StrCat(reflection->GetUInt64(message, field));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE:
        value = absl::StrCat(reflection->GetDouble(message, field));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_BOOL:
        value = reflection->GetBool(message, field) ? "true" : "false";
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_STRING:
        value = reflection->GetString(message, field);
        break;
      default:
        continue;
    }
    std::printf("  %-26s %s\n", field->name().c_str(), value.c_str());
  }
}

int RunInfo(const CommonFlags& common, const std::vector<std::string>& args) {
  if (!args.empty()) return UsageError("info takes no arguments");
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  grpc::ClientContext context;
  SetDeadline(common, context);
  v1::GetServerInfoResponse response;
  grpc::Status status =
      stub->GetServerInfo(&context, v1::GetServerInfoRequest(), &response);
  if (!status.ok()) return ReportError(status);
  if (Jsonl()) return PrintJsonLine(response) ? kExitOk : kExitFailure;
  std::vector<std::string> tables;
  for (const v1::TableInfo& t : response.tables()) tables.push_back(t.name());
  std::printf("version %s\n", response.version().c_str());
  std::printf("tables  %s\n",
              tables.empty() ? "(none)" : absl::StrJoin(tables, ", ").c_str());
  std::printf("limits:\n");
  PrintFields(response.limits());
  return kExitOk;
}

}  // namespace

void AddInfoCommand(CommandLine& line) {
  line.Add("info", "The server's version, tables and limits (GetServerInfo)")
      .Runs(RunInfo);
}

}  // namespace kplan::client
