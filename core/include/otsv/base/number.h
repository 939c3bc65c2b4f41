#pragma once

// Text to number, with one grammar for every reader (label files, CSV cells, JSON-less
// text formats, UDP messages, command-line lists), so that a field one reader accepts is
// not refused by another:
//
//  - the whole field is the number: no surrounding spaces, no trailing text (callers split
//    and trim their fields first);
//  - decimal or scientific notation as std::from_chars reads it ("12", "-0.5", "3e-2");
//    no hexadecimal ("0x10", "0x1p3"), no digit separators;
//  - one optional leading '+' ("+4" is 4; "+-4" and "++4" are refused), which some
//    writers emit and from_chars alone refuses;
//  - a value out of the type's range ("1e999", an integer past 2^63) is refused rather
//    than rounded or wrapped.
//
// Use std::from_chars directly only where a format needs a different grammar, and say so.

#include <charconv>
#include <optional>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace otsv {

namespace internal {
// Drops one leading '+' unless a sign follows it; an empty view means "refuse".
inline std::string_view StripPlus(std::string_view field) {
  if (field.empty() || field.front() != '+') return field;
  field.remove_prefix(1);
  if (!field.empty() && (field.front() == '+' || field.front() == '-')) return {};
  return field;
}
}  // namespace internal

// Any double the grammar reads, including "inf" and "nan" (callers that tell "not a
// number" from "not a finite number" need both); nullopt for anything else.
inline std::optional<double> ParseNumber(std::string_view field) {
  field = internal::StripPlus(field);
  if (field.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || end != field.data() + field.size()) return std::nullopt;
  return v;
}

// A finite double, or nullopt (also for "inf", "nan").
inline std::optional<double> ParseFiniteNumber(std::string_view field) {
  const std::optional<double> v = ParseNumber(field);
  if (!v || *v - *v != 0.0) return std::nullopt;  // inf - inf and nan - nan are nan
  return v;
}

// An integer of type Int in its range, or nullopt ("-1" for an unsigned type is refused).
template <typename Int>
std::optional<Int> ParseInteger(std::string_view field) {
  static_assert(std::is_integral_v<Int> && !std::is_same_v<Int, bool>);
  field = internal::StripPlus(field);
  if (field.empty()) return std::nullopt;
  Int v{};
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || end != field.data() + field.size()) return std::nullopt;
  return v;
}

}  // namespace otsv
