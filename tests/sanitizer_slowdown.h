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

}  // namespace otsv::testing
