#pragma once
// The one strict number parser of every reader and option (CLI, task file, CSV, URDF, Python): a number is
// the whole text in decimal (an optional sign, digits, a point, an exponent), finite and in the range its
// use can take. No hex, no "+-1", no nan or inf, no surrounding text; integers are never wrapped.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace lspbd {

//! The number `text` is, or nullopt when it is not one strict finite decimal number (a leading '+' is
//! allowed before a digit or a point, never before another sign).
[[nodiscard]] std::optional<double> to_real(std::string_view text) noexcept;

//! The whole number `text` is (decimal digits with an optional sign), or nullopt when it is not one or does
//! not fit a long long (never wrapped).
[[nodiscard]] std::optional<long long> to_integer(std::string_view text) noexcept;

//! Why to_real refused `text`: "is not finite" (nan, inf), "is out of range" (beyond a double) or "is not a
//! number"; "" when it did not.
[[nodiscard]] std::string number_problem(std::string_view text);

//! to_real, in [lo, hi]; throws InvalidArgument "<what>: '<text>' is not a finite number" or
//! "<what>: <v> is out of range (lo to hi)". `what` names the option or the file, line and key.
double parse_real(std::string_view text, const std::string& what, double lo = -1e300, double hi = 1e300);

//! to_integer, in [lo, hi]; throws InvalidArgument "<what>: '<text>' is not a whole number from lo to hi".
long long parse_integer(std::string_view text, const std::string& what, long long lo, long long hi);

//! True when `text` is valid UTF-8 (no overlong forms, surrogates or values beyond U+10FFFF): names go into
//! JSON files, which hold UTF-8 only.
[[nodiscard]] bool is_utf8(std::string_view text) noexcept;

//! Limit: the longest name (a CSV column, a demonstration set, an obstacle, a task), in bytes.
inline constexpr std::size_t kMaxNameBytes = 256;

//! `text` quoted for a message: at most 80 characters of it (longer ones are cut, with their length said),
//! control and non-ASCII bytes as \xHH, so that a message never echoes a huge or binary field back.
[[nodiscard]] std::string quoted(std::string_view text);

}  // namespace lspbd
