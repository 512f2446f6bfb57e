// kplan complexity: one EstimateComplexity request for all sequences, one
// value per line in input order, printed with full double precision.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/request_flags.h"
#include "kplan/v1/planner.grpc.pb.h"

ABSL_FLAG(std::string, input, "",
          "File with one sequence per line ('-' for stdin); instead of SEQ...");
ABSL_FLAG(bool, blocks, false,
          "Also print each BDM decomposition: value, then block:count:ctm");

namespace kplan::client {
namespace {

bool ReadSequences(const std::string& path, std::vector<std::string>* out,
                   std::string* error) {
  std::ifstream file;
  std::istream* in = &std::cin;
  if (path != "-") {
    file.open(path);
    if (!file) {
      *error = "cannot open --input " + path;
      return false;
    }
    in = &file;
  }
  std::string line;
  while (std::getline(*in, line)) {
    absl::StripAsciiWhitespace(&line);
    if (!line.empty() && line[0] != '#') out->push_back(line);
  }
  return true;
}

}  // namespace

int RunComplexity(const std::vector<std::string>& args) {
  v1::EstimateComplexityRequest request;
  if (absl::Status s = ApplyEstimatorFlags(request.mutable_estimator());
      !s.ok()) {
    return UsageError(std::string(s.message()));
  }
  request.set_include_blocks(absl::GetFlag(FLAGS_blocks));

  std::vector<std::string> sequences = args;
  const std::string input = absl::GetFlag(FLAGS_input);
  if (!input.empty()) {
    if (!sequences.empty()) {
      return UsageError("give sequences as arguments or --input, not both");
    }
    std::string error;
    if (!ReadSequences(input, &sequences, &error)) return UsageError(error);
  }
  if (sequences.empty()) {
    return UsageError("no sequences: give SEQ... or --input FILE");
  }
  for (std::string& s : sequences) request.add_sequences(std::move(s));

  auto stub = v1::Planner::NewStub(MakeChannel());
  grpc::ClientContext context;
  SetDeadline(context);
  v1::EstimateComplexityResponse response;
  grpc::Status status = stub->EstimateComplexity(&context, request, &response);
  if (!status.ok()) return ReportError(status);
  for (const v1::ComplexityResult& r : response.results()) {
    std::string line = absl::StrCat(absl::StrFormat("%.17g", r.value()));
    for (const v1::BlockTerm& b : r.blocks()) {
      absl::StrAppend(&line, "\t", b.block(), ":", b.count(), ":",
                      absl::StrFormat("%.17g", b.ctm_bits()));
    }
    std::printf("%s\n", line.c_str());
  }
  return kExitOk;
}

}  // namespace kplan::client
