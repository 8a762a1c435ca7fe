#include "lspbd/io/model_file.hpp"

#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"

namespace lspbd {
using detail::cat;
using nlohmann::json;

json read_versioned_json(const std::filesystem::path& path, const std::string& format, int max_version) {
  const std::string file = path.string();
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {  // parse errors, and numbers beyond a double's range
    throw InputError(cat(file, ": not valid JSON (truncated or edited?): ", e.what()));
  }
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string())
    throw InputError(cat(file, ": not an lspbd model file (no \"format\" key)"));
  const auto f = j["format"].get<std::string>();
  if (f != format) throw InputError(cat(file, ": is a '", f, "' file, expected '", format, "'"));
  const auto version = j.contains("version") ? detail::as_int(j["version"]) : std::nullopt;
  if (!version)
    throw InputError(cat(file, ": key 'version' is missing or not an integer (this lspbd reads 1 to ", max_version, ")"));
  const int v = *version;
  if (v < 1 || v > max_version)
    throw InputError(
        cat(file, ": version ", v, " of '", format, "' is not supported (this lspbd reads 1 to ", max_version, ")"));
  return j;
}

}  // namespace lspbd
