// CheckEnum: the one rule for enum fields of a request.
//
// proto3 enums are open: a caller may send any int32 (JSON clients send a
// number, or an older or newer client a value this server does not know),
// and the generated accessor returns it as-is. Every enum field the server
// reads goes through CheckEnum before a switch, so an unknown value is
// INVALID_ARGUMENT naming the field rather than a silent default:
//
//   if (absl::Status s = CheckEnum(request.mode(), "mode"); !s.ok()) ...
//   -> "mode: unknown value 7; known values: COPS_MODE_UNSPECIFIED (0),
//       COPS_MODE_PAPER (1), COPS_MODE_EXACT (2)"
//
// `field` is the path of the field in the request ("estimator.partition",
// "automaton.grid.actions", "hard.method"). Whether the _UNSPECIFIED value
// is allowed, and what it means, stays with the caller.
#ifndef KPLAN_SERVER_ENUM_CHECK_H_
#define KPLAN_SERVER_ENUM_CHECK_H_

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/generated_enum_reflection.h"

namespace kplan::server {

// OK iff `value` is one of the values the generated enum E declares.
// E is a generated proto enum (v1::CopsMode, v1::Partition...).
template <typename E>
absl::Status CheckEnum(E value, absl::string_view field) {
  static_assert(google::protobuf::is_proto_enum<E>::value,
                "CheckEnum takes a generated protobuf enum");
  const google::protobuf::EnumDescriptor* d =
      google::protobuf::GetEnumDescriptor<E>();
  const int number = static_cast<int>(value);
  if (d->FindValueByNumber(number) != nullptr) return absl::OkStatus();
  std::string known;
  for (int i = 0; i < d->value_count(); ++i) {
    absl::StrAppend(&known, i == 0 ? "" : ", ", d->value(i)->name(), " (",
                    d->value(i)->number(), ")");
  }
  return absl::InvalidArgumentError(absl::StrCat(
      field, ": unknown value ", number, "; known values: ", known));
}

}  // namespace kplan::server

#endif  // KPLAN_SERVER_ENUM_CHECK_H_
