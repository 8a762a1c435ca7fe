#pragma once
// Typed access to JSON values with messages that name the file and key.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace lspbd::detail {

nlohmann::json matrix_to_json(const Eigen::Ref<const Eigen::MatrixXd>& m);  // array of rows
nlohmann::json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v);

const nlohmann::json& get_key(const nlohmann::json& j, const char* key, const std::string& where);
double get_number(const nlohmann::json& j, const char* key, const std::string& where);
//! `v` as an int when it is an integer that fits one (never wrapped).
std::optional<int> as_int(const nlohmann::json& v);
int get_int(const nlohmann::json& j, const char* key, const std::string& where);
std::string get_string(const nlohmann::json& j, const char* key, const std::string& where);
std::vector<std::string> get_strings(const nlohmann::json& j, const char* key, const std::string& where);
Eigen::VectorXd get_vector(const nlohmann::json& j, const char* key, const std::string& where);
Eigen::MatrixXd get_matrix(const nlohmann::json& j, const char* key, const std::string& where);

}  // namespace lspbd::detail
