// The model-file readers on arbitrary bytes; a model they accept must evaluate to finite values.
#include <Eigen/Core>

#include "fuzz_util.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/io/model_file.hpp"
#include "lspbd/learn/lssvm_file.hpp"
#include "lspbd/motion/motion_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lspbd::fuzz::scratch_file("model.json", data, size);
  try {
    const auto m = lspbd::load_motion_model(path);
    const Eigen::MatrixXd X = Eigen::MatrixXd::Zero(1, m->state_dim());
    if (!m->evaluate_rows(X).allFinite()) __builtin_trap();
  } catch (const lspbd::Error&) {
  }
  try {
    const auto f = lspbd::load_lssvm(path);
    if (!f.model.predict(Eigen::MatrixXd::Zero(1, f.model.input_dim())).allFinite()) __builtin_trap();
  } catch (const lspbd::Error&) {
  }
  return 0;
}
