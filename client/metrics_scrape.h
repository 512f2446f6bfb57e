// Reading a running kplan-server's Prometheus endpoint from outside: a
// blocking HTTP/1.0 GET with a socket timeout, and the lookup of one sample
// in the text exposition format. Used by the load tool's RSS probe and by
// the tests that check the server's counters.
#ifndef KPLAN_CLIENT_METRICS_SCRAPE_H_
#define KPLAN_CLIENT_METRICS_SCRAPE_H_

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace kplan::client {

// The body of "GET `path`" from `host`:`port` (any address family the name
// resolves to). Each socket read or write waits at most 2 s, so a server
// that stops answering costs a bounded wait. UNAVAILABLE naming the host
// and port when it cannot resolve, connect or read a response.
absl::StatusOr<std::string> HttpGet(const std::string& host, int port,
                                    const std::string& path);

// The value of the first sample whose series, exactly as printed (name and
// label set, e.g. `kplan_requests_total{code="OK",method="Cops"}`), is
// `series`. NOT_FOUND if there is none, INVALID_ARGUMENT if its value is
// not a number.
absl::StatusOr<double> FindSample(absl::string_view exposition,
                                  absl::string_view series);

}  // namespace kplan::client

#endif  // KPLAN_CLIENT_METRICS_SCRAPE_H_
