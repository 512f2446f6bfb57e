// Reading a PEM file (TLS certificates and keys of kplan-server and the
// kplan CLI) with the checks gRPC does not make up front: gRPC takes any
// text and fails only at the first handshake, or refuses a port without
// saying why.
//
// Plain functions; thread-safe.
#ifndef KPLAN_CORE_UTIL_PEM_FILE_H_
#define KPLAN_CORE_UTIL_PEM_FILE_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace kplan {

// Larger than any certificate chain or key.
inline constexpr int64_t kMaxPemFileBytes = int64_t{1} << 20;

// The text of the PEM file at `path`, given by `what` (a flag,
// "--tls_ca_file"), which must hold a line "-----BEGIN <...><label>-----"
// (label "CERTIFICATE" or "PRIVATE KEY"; "RSA PRIVATE KEY" and the like match
// the latter) and no encrypted key. Errors name "<what>=<path>": those of
// ReadFileBounded, and INVALID_ARGUMENT "not a PEM file with a <label> (...)"
// or "the key is encrypted; give an unencrypted key".
absl::StatusOr<std::string> ReadPemFile(absl::string_view path,
                                        absl::string_view label,
                                        absl::string_view what);

}  // namespace kplan

#endif  // KPLAN_CORE_UTIL_PEM_FILE_H_
