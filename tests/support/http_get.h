// A minimal blocking HTTP/1.0 GET on loopback, for scraping the server's
// Prometheus endpoint in tests. Returns the body, or "" on any failure.
#ifndef KPLAN_TESTS_SUPPORT_HTTP_GET_H_
#define KPLAN_TESTS_SUPPORT_HTTP_GET_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

namespace kplan::testing {

inline std::string HttpGet(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string response;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    const std::string request = "GET " + path + " HTTP/1.0\r\n\r\n";
    if (write(fd, request.data(), request.size()) ==
        static_cast<ssize_t>(request.size())) {
      char buf[4096];
      ssize_t n;
      while ((n = read(fd, buf, sizeof(buf))) > 0) response.append(buf, n);
    }
  }
  close(fd);
  const size_t body = response.find("\r\n\r\n");
  return body == std::string::npos ? "" : response.substr(body + 4);
}

// The value of the first sample line starting with `series` (e.g.
// "kplan_requests_total{code=\"OK\",method=\"Cops\"}"), or -1.
inline double MetricValue(const std::string& metrics,
                          const std::string& series) {
  size_t pos = 0;
  while ((pos = metrics.find(series, pos)) != std::string::npos) {
    if (pos == 0 || metrics[pos - 1] == '\n') {
      const size_t space = metrics.find(' ', pos + series.size());
      if (space == pos + series.size()) {
        return std::stod(metrics.substr(space + 1));
      }
    }
    pos += series.size();
  }
  return -1;
}

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_HTTP_GET_H_
