#include "client/rss_probe.h"

#include <string>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "client/metrics_scrape.h"
#include "core/util/read_file.h"

namespace kplan::client {
namespace {

constexpr char kGauge[] = "kplan_process_resident_memory_bytes";

}  // namespace

RssProbe RssProbe::ForPid(int pid) {
  RssProbe probe;
  probe.pid_ = pid;
  return probe;
}

absl::StatusOr<RssProbe> RssProbe::ForMetricsUrl(const std::string& url) {
  absl::string_view rest = url;
  absl::ConsumePrefix(&rest, "http://");
  RssProbe probe;
  const size_t slash = rest.find('/');
  probe.path_ = slash == absl::string_view::npos
                    ? "/metrics"
                    : std::string(rest.substr(slash));
  const absl::string_view authority = rest.substr(0, slash);
  const size_t colon = authority.rfind(':');
  if (colon == absl::string_view::npos ||
      !absl::SimpleAtoi(authority.substr(colon + 1), &probe.port_) ||
      colon == 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--metrics_url must be [http://]HOST:PORT[/PATH], got ", url));
  }
  probe.host_ = std::string(authority.substr(0, colon));
  return probe;
}

absl::StatusOr<double> RssProbe::Read() const {
  if (pid_ > 0) {
    absl::StatusOr<std::string> status = ReadFileBounded(
        absl::StrCat("/proc/", pid_, "/status"), kMaxProcFileBytes);
    if (!status.ok()) {
      return absl::UnavailableError(absl::StrCat("no process ", pid_));
    }
    for (absl::string_view v : absl::StrSplit(*status, '\n')) {
      if (!absl::ConsumePrefix(&v, "VmRSS:")) continue;
      v = absl::StripAsciiWhitespace(v);
      absl::ConsumeSuffix(&v, "kB");
      double kib;
      if (absl::SimpleAtod(absl::StripAsciiWhitespace(v), &kib)) {
        return kib * 1024;
      }
    }
    return absl::NotFoundError(absl::StrCat("no VmRSS for process ", pid_));
  }
  absl::StatusOr<std::string> body = HttpGet(host_, port_, path_);
  if (!body.ok()) return body.status();
  absl::StatusOr<double> bytes = FindSample(*body, kGauge);
  if (absl::IsNotFound(bytes.status())) {
    return absl::NotFoundError(
        absl::StrCat(Source(), " has no ", kGauge, " sample"));
  }
  return bytes;
}

std::string RssProbe::Source() const {
  if (pid_ > 0) return absl::StrCat("pid ", pid_);
  return absl::StrCat("http://", host_, ":", port_, path_);
}

}  // namespace kplan::client
