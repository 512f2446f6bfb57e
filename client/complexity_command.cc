// kplan complexity: EstimateComplexity requests of --batch sequences, one
// line per sequence in input order: the value with full double precision
// (text), or a kplan.v1.SequenceComplexity (jsonl).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "client/channel.h"
#include "client/commands.h"
#include "client/output.h"
#include "client/request_flags.h"
#include "core/util/read_file.h"
#include "kplan/v1/cli.pb.h"
#include "kplan/v1/planner.grpc.pb.h"

namespace kplan::client {
namespace {

struct ComplexityFlags {
  EstimatorFlags estimator;
  std::string input;
  int batch = 10000;
  bool blocks = false;
};

bool ReadSequences(const std::string& path, std::vector<std::string>* out,
                   std::string* error) {
  auto add = [out](absl::string_view line) {
    line = absl::StripAsciiWhitespace(line);
    if (!line.empty() && line[0] != '#') out->emplace_back(line);
  };
  if (path == "-") {
    for (std::string line; std::getline(std::cin, line);) add(line);
    return true;
  }
  absl::StatusOr<std::string> text =
      ReadFileBounded(path, kMaxInputFileBytes, "--input");
  if (!text.ok()) {
    *error = std::string(text.status().message());
    return false;
  }
  for (absl::string_view line : absl::StrSplit(*text, '\n')) add(line);
  return true;
}

int RunComplexity(const ComplexityFlags& flags, const CommonFlags& common,
                  const std::vector<std::string>& args) {
  v1::EstimateComplexityRequest request;
  ApplyEstimatorFlags(flags.estimator, request.mutable_estimator());
  request.set_include_blocks(flags.blocks);

  std::vector<std::string> sequences = args;
  const std::string& input = flags.input;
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
  const int batch = flags.batch;
  auto stub = v1::Planner::NewStub(MakeChannel(common));
  // One request per batch, in input order, so any input size works.
  for (size_t first = 0; first < sequences.size(); first += batch) {
    request.clear_sequences();
    const size_t last = std::min(sequences.size(), first + batch);
    for (size_t i = first; i < last; ++i) request.add_sequences(sequences[i]);
    grpc::ClientContext context;
    SetDeadline(common, context);
    v1::EstimateComplexityResponse response;
    grpc::Status status =
        stub->EstimateComplexity(&context, request, &response);
    if (!status.ok()) return ReportError(status);
    for (int i = 0; i < response.results_size(); ++i) {
      const v1::ComplexityResult& r = response.results(i);
      if (Jsonl()) {
        v1::SequenceComplexity line;
        line.set_index(static_cast<int64_t>(first) + i);
        line.set_sequence(sequences[first + i]);
        *line.mutable_result() = r;
        if (!PrintJsonLine(line)) return kExitFailure;
        continue;
      }
      std::string line = absl::StrFormat("%.17g", r.value());
      for (const v1::BlockTerm& b : r.blocks()) {
        absl::StrAppend(&line, "\t", b.block(), ":", b.count(), ":",
                        absl::StrFormat("%.17g", b.ctm_bits()));
      }
      std::printf("%s\n", line.c_str());
    }
  }
  return kExitOk;
}

}  // namespace

void AddComplexityCommand(CommandLine& line) {
  Command& command = line.Add(
      "complexity",
      "Estimate the complexity of digit-string sequences (SEQ... or --input "
      "FILE; one value per line, in order)");
  ComplexityFlags* flags = command.Runs(RunComplexity);
  command.Args("SEQ", "Sequences of digits, e.g. 0123");
  AddEstimatorFlags(command, &flags->estimator);
  command.Group("Input and output");
  command.Text("input", &flags->input,
               "File with one sequence per line ('-' for stdin); instead of "
               "SEQ...");
  command.Integer("batch", &flags->batch, 1,
                  "Sequences per request (default 10000; the server's "
                  "--max_batch_sequences caps it)");
  command.Bool("blocks", &flags->blocks,
               "Also print each BDM decomposition: value, then "
               "block:count:ctm");
}

}  // namespace kplan::client
