#include "client/rss_probe.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace kplan::client {
namespace {

constexpr char kGauge[] = "kplan_process_resident_memory_bytes";

// A blocking HTTP/1.0 GET with a 2 s socket timeout; returns the body.
absl::StatusOr<std::string> HttpGet(const std::string& host, int port,
                                    const std::string& path) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) !=
          0 ||
      found == nullptr) {
    return absl::UnavailableError(absl::StrCat("cannot resolve ", host));
  }
  int fd = -1;
  for (addrinfo* a = found; a != nullptr && fd < 0; a = a->ai_next) {
    fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
    if (fd < 0) continue;
    timeval timeout{2, 0};
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
    setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
    if (connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      close(fd);
      fd = -1;
    }
  }
  freeaddrinfo(found);
  if (fd < 0) {
    return absl::UnavailableError(
        absl::StrCat("cannot connect to ", host, ":", port));
  }
  const std::string request =
      absl::StrCat("GET ", path, " HTTP/1.0\r\nHost: ", host, "\r\n\r\n");
  std::string response;
  if (write(fd, request.data(), request.size()) ==
      static_cast<ssize_t>(request.size())) {
    char buf[8192];
    ssize_t n;
    while ((n = read(fd, buf, sizeof(buf))) > 0) response.append(buf, n);
  }
  close(fd);
  const size_t body = response.find("\r\n\r\n");
  if (body == std::string::npos) {
    return absl::UnavailableError(
        absl::StrCat("no HTTP response from ", host, ":", port, path));
  }
  return response.substr(body + 4);
}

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
    std::ifstream in(absl::StrCat("/proc/", pid_, "/status"));
    if (!in) {
      return absl::UnavailableError(absl::StrCat("no process ", pid_));
    }
    std::string line;
    while (std::getline(in, line)) {
      absl::string_view v = line;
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
  for (absl::string_view line : absl::StrSplit(*body, '\n')) {
    if (!absl::ConsumePrefix(&line, kGauge) || !absl::ConsumePrefix(&line, " "))
      continue;
    double bytes;
    if (absl::SimpleAtod(absl::StripAsciiWhitespace(line), &bytes)) {
      return bytes;
    }
  }
  return absl::NotFoundError(
      absl::StrCat(Source(), " has no ", kGauge, " sample"));
}

std::string RssProbe::Source() const {
  if (pid_ > 0) return absl::StrCat("pid ", pid_);
  return absl::StrCat("http://", host_, ":", port_, path_);
}

}  // namespace kplan::client
