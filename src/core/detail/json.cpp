#include "core/detail/json.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd::detail {
using nlohmann::json;

json matrix_to_json(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

json vector_to_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

const json& get_key(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(cat(where, ": key '", key, "' is missing"));
  return j[key];
}

double get_number(const json& j, const char* key, const std::string& where) {
  const json& v = get_key(j, key, where);
  if (!v.is_number()) throw InputError(cat(where, ": key '", key, "' is not a number"));
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(cat(where, ": key '", key, "' is not finite"));
  return d;
}

std::optional<int> as_int(const json& v) {
  // get<int>() of 4294967297 wraps to 1: the value is taken as 64 bits and checked first.
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())) return static_cast<int>(u);
  } else if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max()) return static_cast<int>(i);
  }
  return std::nullopt;
}

int get_int(const json& j, const char* key, const std::string& where) {
  const auto v = as_int(get_key(j, key, where));
  if (!v) throw InputError(cat(where, ": key '", key, "' is not an integer (of at most 10 digits)"));
  return *v;
}

std::string get_string(const json& j, const char* key, const std::string& where) {
  const json& v = get_key(j, key, where);
  if (!v.is_string()) throw InputError(cat(where, ": key '", key, "' is not a string"));
  return v.get<std::string>();
}

std::vector<std::string> get_strings(const json& j, const char* key, const std::string& where) {
  const json& v = get_key(j, key, where);
  if (!v.is_array()) throw InputError(cat(where, ": key '", key, "' is not an array of strings"));
  std::vector<std::string> out;
  for (const auto& e : v) {
    if (!e.is_string()) throw InputError(cat(where, ": key '", key, "' is not an array of strings"));
    out.push_back(e.get<std::string>());
  }
  return out;
}

Eigen::VectorXd get_vector(const json& j, const char* key, const std::string& where) {
  const json& v = get_key(j, key, where);
  if (!v.is_array()) throw InputError(cat(where, ": key '", key, "' is not an array of numbers"));
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) throw InputError(cat(where, ": key '", key, "' entry ", i, " is not a number"));
    out(static_cast<Eigen::Index>(i)) = v[i].get<double>();
  }
  return out;
}

Eigen::MatrixXd get_matrix(const json& j, const char* key, const std::string& where) {
  const json& v = get_key(j, key, where);
  if (!v.is_array() || v.empty()) throw InputError(cat(where, ": key '", key, "' is not a non-empty array of rows"));
  const size_t cols = v[0].is_array() ? v[0].size() : 0;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(cols));
  for (size_t r = 0; r < v.size(); ++r) {
    if (!v[r].is_array() || v[r].size() != cols)
      throw InputError(cat(where, ": key '", key, "' row ", r, " is not an array of ", cols, " numbers"));
    for (size_t c = 0; c < cols; ++c) {
      if (!v[r][c].is_number())
        throw InputError(cat(where, ": key '", key, "' row ", r, " entry ", c, " is not a number"));
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = v[r][c].get<double>();
    }
  }
  return out;
}

}  // namespace lspbd::detail
