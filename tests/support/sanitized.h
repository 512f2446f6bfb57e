// kSanitized: whether this test binary is built with ASan or TSan. RSS means
// little there (freed memory sits in quarantine or shadow state), so tests
// skip their memory bounds in such builds.
//
// kThreadSanitized: built with TSan, which finds races between threads only
// and runs compute 5-15x slower: long single-threaded computations skip
// there, and threaded ones run their smallest cases (the plain and ASan
// suites run them whole).
#ifndef KPLAN_TESTS_SUPPORT_SANITIZED_H_
#define KPLAN_TESTS_SUPPORT_SANITIZED_H_

namespace kplan::testing {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

#if defined(__SANITIZE_THREAD__)
inline constexpr bool kThreadSanitized = true;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
inline constexpr bool kThreadSanitized = true;
#else
inline constexpr bool kThreadSanitized = false;
#endif
#else
inline constexpr bool kThreadSanitized = false;
#endif

}  // namespace kplan::testing

#endif  // KPLAN_TESTS_SUPPORT_SANITIZED_H_
