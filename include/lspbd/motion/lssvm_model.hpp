#pragma once
// The paper's method: a motion model whose f is an LS-SVM (eq. 3-7), of any of the three formalisms.
// Concrete model: outside its own source, the motion layer reaches it only through the registry.
#include <Eigen/Core>
#include <memory>
#include <optional>

#include "lspbd/learn/lssvm.hpp"
#include "lspbd/motion/motion_model.hpp"

namespace lspbd {

//! A motion model whose f is an LS-SVM (the paper's method), of any of the three formalisms.
class LssvmMotionModel final : public MotionModel {
 public:
  LssvmMotionModel(ModelType type, std::vector<std::string> names, Eigen::VectorXd goal, DemoSummary summary,
                   Lssvm regressor);
  [[nodiscard]] const Lssvm& regressor() const noexcept { return regressor_; }
  [[nodiscard]] nlohmann::json to_json() const override;

 protected:
  void compute(const Eigen::Ref<const Eigen::VectorXd>& s_G, Eigen::Ref<Eigen::VectorXd> out) const noexcept override;
  //! Analytic: the LS-SVM's value and directional derivative in one pass (fd_step unused).
  void compute_with_derivative(const Eigen::Ref<const Eigen::VectorXd>& s_G,
                               const Eigen::Ref<const Eigen::VectorXd>& direction, double fd_step,
                               Eigen::Ref<Eigen::VectorXd> out,
                               Eigen::Ref<Eigen::VectorXd> dout) const noexcept override;

 private:
  Lssvm regressor_;
};

//! Trains an LS-SVM motion model (validates demos and options; throws InvalidArgument / NumericalError).
[[nodiscard]] std::unique_ptr<LssvmMotionModel> train(const Demonstrations& demos, const TrainOptions& options);

}  // namespace lspbd
