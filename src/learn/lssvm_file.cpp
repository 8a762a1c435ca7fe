#include "lspbd/learn/lssvm_file.hpp"

#include <nlohmann/json.hpp>

#include "core/detail/format.hpp"
#include "core/detail/json.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/io.hpp"
#include "lspbd/io/model_file.hpp"

namespace lspbd {
using detail::cat;
using nlohmann::json;

json lssvm_to_json(const Lssvm& model) {
  return json{{"sigma", model.params().sigma},
              {"C", model.params().C},
              {"bias_term", model.params().bias},  // false: fitted without b (eq. 5's bias fixed at 0)
              {"rcond", model.fit_info().rcond},
              {"nystrom_landmarks", model.fit_info().landmarks},  // 0: the exact dual solution
              {"support", detail::matrix_to_json(model.support())},
              {"alpha", detail::matrix_to_json(model.alpha())},
              {"bias", detail::vector_to_json(model.bias())}};
}

Lssvm lssvm_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(cat(where, ": expected an object"));
  LssvmParams p;
  p.sigma = detail::get_number(j, "sigma", where);
  p.C = detail::get_number(j, "C", where);
  if (j.contains("bias_term")) {
    if (!j["bias_term"].is_boolean()) throw InputError(cat(where, ": 'bias_term' must be true or false"));
    p.bias = j["bias_term"].get<bool>();
  }
  auto support = detail::get_matrix(j, "support", where);
  auto alpha = detail::get_matrix(j, "alpha", where);
  auto bias = detail::get_vector(j, "bias", where);
  LssvmFitInfo info;
  if (j.contains("rcond") && j["rcond"].is_number()) info.rcond = j["rcond"].get<double>();
  if (j.contains("nystrom_landmarks")) info.landmarks = detail::get_int(j, "nystrom_landmarks", where);
  try {
    return Lssvm::from_parts(p, std::move(support), std::move(alpha), std::move(bias), info);
  } catch (const InvalidArgument& e) {
    throw InputError(cat(where, ": ", e.what()));
  }
}

void save_lssvm(const std::filesystem::path& path, const LssvmFile& file) {
  if (static_cast<Eigen::Index>(file.input_names.size()) != file.model.input_dim() ||
      static_cast<Eigen::Index>(file.output_names.size()) != file.model.output_dim())
    throw InvalidArgument(cat(path.string(), ": names do not match the model's input and output sizes"));
  const json j{{"format", kLssvmFormat},
               {"version", kLssvmVersion},
               {"input_names", file.input_names},
               {"output_names", file.output_names},
               {"lssvm", lssvm_to_json(file.model)}};
  write_versioned_json(path, j);
}

LssvmFile load_lssvm(const std::filesystem::path& path) {
  const std::string fname = path.string();
  const json j = read_versioned_json(path, kLssvmFormat, kLssvmVersion);
  LssvmFile f;
  f.input_names = detail::get_strings(j, "input_names", fname);
  f.output_names = detail::get_strings(j, "output_names", fname);
  if (!j.contains("lssvm")) throw InputError(cat(fname, ": key 'lssvm' is missing"));
  f.model = lssvm_from_json(j["lssvm"], cat(fname, ": key 'lssvm'"));
  if (static_cast<Eigen::Index>(f.input_names.size()) != f.model.input_dim() ||
      static_cast<Eigen::Index>(f.output_names.size()) != f.model.output_dim())
    throw InputError(cat(fname, ": ", f.input_names.size(), " input names and ", f.output_names.size(),
                         " output names for a model of ", f.model.input_dim(), " inputs and ", f.model.output_dim(),
                         " outputs"));
  return f;
}

}  // namespace lspbd
