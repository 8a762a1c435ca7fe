#include "lspbd/core/parse.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;

namespace {
bool starts_number(std::string_view s) { return !s.empty() && ((s[0] >= '0' && s[0] <= '9') || s[0] == '.'); }
}  // namespace

std::optional<double> to_real(std::string_view text) noexcept {
  std::string_view s = text;
  if (!s.empty() && s[0] == '+')
    s.remove_prefix(1);
  else if (!s.empty() && s[0] == '-')
    s.remove_prefix(1);
  // from_chars takes "inf", "nan" and a '-' of its own: only digits or a point may follow the one sign.
  if (!starts_number(s)) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ptr != s.data() + s.size()) return std::nullopt;
  if (r.ec == std::errc::result_out_of_range) {
    // Underflow reads as zero (a value too small to matter); overflow is not a finite number.
    const auto e = s.find_first_of("eE");
    if (e == std::string_view::npos || s.substr(e + 1).find('-') == std::string_view::npos) return std::nullopt;
    v = 0;
  } else if (r.ec != std::errc()) {
    return std::nullopt;
  }
  if (!std::isfinite(v)) return std::nullopt;
  return text[0] == '-' ? -v : v;
}

std::optional<long long> to_integer(std::string_view text) noexcept {
  std::string_view s = text;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const bool negative = !s.empty() && s[0] == '-';
  if (negative && text[0] == '+') return std::nullopt;
  if (s.size() <= static_cast<size_t>(negative) || !(s[negative] >= '0' && s[negative] <= '9')) return std::nullopt;
  long long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;  // out of range: never wrapped
  return v;
}

std::string number_problem(std::string_view text) {
  if (to_real(text)) return {};
  std::string_view s = text;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  std::string lower(s.substr(0, 9));
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s.size() <= 8 && (lower == "nan" || lower == "inf" || lower == "infinity" || lower == ".nan" || lower == ".inf"))
    return "is not finite";
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (starts_number(s) && r.ec == std::errc::result_out_of_range && r.ptr == s.data() + s.size())
    return "is out of range";
  return "is not a number";
}

double parse_real(std::string_view text, const std::string& what, double lo, double hi) {
  const auto v = to_real(text);
  if (!v) throw InvalidArgument(cat(what, ": ", lspbd::quoted(text), " ", number_problem(text)));
  if (!(*v >= lo && *v <= hi)) throw InvalidArgument(cat(what, ": ", *v, " is out of range (", lo, " to ", hi, ")"));
  return *v;
}

long long parse_integer(std::string_view text, const std::string& what, long long lo, long long hi) {
  const auto v = to_integer(text);
  if (!v || *v < lo || *v > hi)
    throw InvalidArgument(cat(what, ": ", lspbd::quoted(text), " is not a whole number from ", lo, " to ", hi));
  return *v;
}

bool is_utf8(std::string_view text) noexcept {
  size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    int more = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xe0) == 0xc0) {
      more = 1, cp = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      more = 2, cp = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      more = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + static_cast<size_t>(more) >= text.size()) return false;  // cut short
    for (int k = 1; k <= more; ++k) {
      const auto d = static_cast<unsigned char>(text[i + static_cast<size_t>(k)]);
      if ((d & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3f);
    }
    static constexpr unsigned kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[more] || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += static_cast<size_t>(more) + 1;
  }
  return true;
}

std::string quoted(std::string_view text) {
  constexpr size_t kShown = 80;
  std::string out = "'";
  for (size_t i = 0; i < text.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c >= 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  out += '\'';
  if (text.size() > kShown) out += cat("... (", text.size(), " characters)");
  return out;
}

}  // namespace lspbd
