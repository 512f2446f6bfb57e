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
#include "kplan/v1/planner.grpc.pb.h"

ABSL_FLAG(std::string, table, "", "CTM table name (see kplan tables)");
ABSL_FLAG(std::string, partition, "recursive",
          "ignore, recursive or correlated");
ABSL_FLAG(int, block, -1, "Block length (default: 12 or the table's max)");
ABSL_FLAG(int, min_length, -1, "recursive: shortest tail kept (default 2)");
ABSL_FLAG(int, shift, -1, "correlated: distance between blocks (default 1)");
ABSL_FLAG(std::string, estimator, "bdm", "bdm or lz76");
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
  v1::Estimator* estimator = request.mutable_estimator();
  const std::string kind = absl::GetFlag(FLAGS_estimator);
  if (kind == "bdm") {
    estimator->set_kind(v1::ESTIMATOR_KIND_BDM);
  } else if (kind == "lz76") {
    estimator->set_kind(v1::ESTIMATOR_KIND_LZ76);
  } else {
    return UsageError("--estimator must be bdm or lz76, got " + kind);
  }
  estimator->set_table(absl::GetFlag(FLAGS_table));
  const std::string partition = absl::GetFlag(FLAGS_partition);
  if (partition == "ignore") {
    estimator->set_partition(v1::PARTITION_IGNORE);
  } else if (partition == "recursive") {
    estimator->set_partition(v1::PARTITION_RECURSIVE);
  } else if (partition == "correlated") {
    estimator->set_partition(v1::PARTITION_CORRELATED);
  } else {
    return UsageError(
        "--partition must be ignore, recursive or correlated, got " +
        partition);
  }
  // -1 means "unset": the server applies its documented default.
  if (absl::GetFlag(FLAGS_block) != -1) {
    estimator->set_block(absl::GetFlag(FLAGS_block));
  }
  if (absl::GetFlag(FLAGS_min_length) != -1) {
    estimator->set_min_length(absl::GetFlag(FLAGS_min_length));
  }
  if (absl::GetFlag(FLAGS_shift) != -1) {
    estimator->set_shift(absl::GetFlag(FLAGS_shift));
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
