// The matrix CSV reader on arbitrary bytes, and the write-read round trip of what it accepts.
#include "core/detail/csv.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto csv =
        lspbd::detail::parse_numeric_csv(std::string_view(reinterpret_cast<const char*>(data), size), "in");
    const std::string text = lspbd::format_matrix_csv({csv.header, csv.values});
    const auto back = lspbd::detail::parse_numeric_csv(text, "round trip");
    if (back.values != csv.values || back.header != csv.header) __builtin_trap();  // must round-trip exactly
  } catch (const lspbd::Error&) {
  }
  return 0;
}
