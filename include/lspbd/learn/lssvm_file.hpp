#pragma once
// LS-SVM model files ("lspbd-lssvm", what `lspbd lssvm fit` writes) and the regressor as JSON, embedded in the
// motion model files. The versioned-file frame is io/model_file.hpp.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "lspbd/learn/lssvm.hpp"

namespace lspbd {

//! An LS-SVM with the names of its input and output columns: what `lspbd lssvm fit` writes.
struct LssvmFile {
  Lssvm model;
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;
};

inline constexpr const char* kLssvmFormat = "lspbd-lssvm";
inline constexpr int kLssvmVersion = 1;

//! Saves atomically (temp file + rename).
void save_lssvm(const std::filesystem::path& path, const LssvmFile& file);
//! Loads and validates; throws InputError naming the file and what is wrong.
[[nodiscard]] LssvmFile load_lssvm(const std::filesystem::path& path);

//! The regressor as a JSON object (doubles round-trip exactly), for embedding in other model files.
[[nodiscard]] nlohmann::json lssvm_to_json(const Lssvm& model);
//! Inverse of lssvm_to_json; `where` prefixes error messages (e.g. "model.json: key 'lssvm'").
[[nodiscard]] Lssvm lssvm_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace lspbd
