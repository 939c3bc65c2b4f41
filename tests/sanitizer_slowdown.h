#pragma once

namespace otsv::testing {

// How many times slower the sanitizer builds (cmake/Sanitizers.cmake, scripts/sanitize) run
// this code, roughly. Only bounds that measure the machine's speed scale by it, never a
// deadline that the code itself must keep.
#if defined(__SANITIZE_THREAD__)
inline constexpr double kSanitizerSlowdown = 20.0;
#elif defined(__SANITIZE_ADDRESS__)
inline constexpr double kSanitizerSlowdown = 4.0;
#else
inline constexpr double kSanitizerSlowdown = 1.0;
#endif

// Whether a child forked from this (multi-threaded) test process may start threads of its
// own. Not under ThreadSanitizer, which does not support it: with die_after_fork=0 such a
// child still dies at random ("ThreadSanitizer: dup thread with used id"), so the tests
// that run a pipeline in a forked child skip there and run in the default and ASan builds.
#if defined(__SANITIZE_THREAD__)
inline constexpr bool kThreadsInForkedChildren = false;
#else
inline constexpr bool kThreadsInForkedChildren = true;
#endif

}  // namespace otsv::testing
