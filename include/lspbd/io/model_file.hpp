#pragma once
// Versioned JSON model files. A file is {"format": "...", "version": N, ...}; readers reject another
// format, an unknown version, a truncated or hand-broken file with a message naming the file and key.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace lspbd {

//! Parses a JSON file and checks its "format" and "version" (version <= max_version).
//! Writes a model file atomically after checking that the reader will take it back: a non-finite number
//! (which JSON cannot hold: it would be written as null) is refused naming its key.
void write_versioned_json(const std::filesystem::path& path, const nlohmann::json& j);

[[nodiscard]] nlohmann::json read_versioned_json(const std::filesystem::path& path, const std::string& format,
                                                 int max_version);

}  // namespace lspbd
