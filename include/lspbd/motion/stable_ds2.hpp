#pragma once
// The stable second-order DS (kind `stable-ds2`): the acceleration field that makes the velocity track a
// stable first-order DS f (kind `stable-ds1`) exactly,
//     xddot = -K (xdot - f(x)) + J_f(x) xdot,
// so that e = xdot - f(x) obeys edot = -K e: the velocity joins f's flow at the rate K, and the motion then
// converges as f does (the proof is in docs/design.md, "The stable second-order DS"). K comes from the
// demonstrations; J_f xdot is f's directional derivative along xdot, computed with f in one pass
// (MotionModel::evaluate_with_derivative: analytic for stable-ds1, a central difference for other kinds).
#include <Eigen/Core>
#include <memory>

#include "lspbd/motion/motion_model.hpp"

namespace lspbd {

struct LearnReport;

class StableDs2Model final : public MotionModel {
 public:
  //! `velocity_model`: a first-order DS of the same names and goal; gain K > 0 (1/s); fd_step > 0: the
  //! length of the difference step along xdot (units) for a velocity model without an analytic derivative.
  //! Throws InvalidArgument on mismatches.
  StableDs2Model(std::vector<std::string> names, Eigen::VectorXd goal, DemoSummary summary,
                 std::unique_ptr<MotionModel> velocity_model, double gain, double fd_step);
  [[nodiscard]] const MotionModel& velocity_model() const noexcept { return *f_; }
  [[nodiscard]] double gain() const noexcept { return gain_; }
  [[nodiscard]] double fd_step() const noexcept { return fd_step_; }
  [[nodiscard]] nlohmann::json to_json() const override;
  [[nodiscard]] bool has_step() const noexcept override { return true; }
  //! f's, of the position: the motion converges as f's does once its velocity has joined f's flow.
  [[nodiscard]] bool has_lyapunov() const noexcept override { return f_->has_lyapunov(); }
  [[nodiscard]] const Wsaqf* lyapunov_function() const noexcept override { return f_->lyapunov_function(); }
  //! f's, once the velocity has joined f's flow (its error decays at K, much faster).
  [[nodiscard]] double guaranteed_rate() const noexcept override { return f_->guaranteed_rate(); }

 protected:
  double compute_lyapunov(const Eigen::Ref<const Eigen::VectorXd>& x_G,
                          Eigen::Ref<Eigen::VectorXd> grad) const noexcept override {
    return f_->lyapunov(x_G, zero_, grad);
  }
  void compute(const Eigen::Ref<const Eigen::VectorXd>& s_G, Eigen::Ref<Eigen::VectorXd> out) const noexcept override;
  //! The exact discretisation of e = xdot - f(x), edot = -K e: x' = x + dt xdot, xdot' = f(x') + exp(-K dt)
  //! (xdot - f(x)). The feed-forward is f's change over the step, not J_f xdot dt: where f turns sharply (the
  //! CLF correction switching on, a crease of V) J_f reaches 1e5 /s and eq. 8 would throw the velocity off.
  //! `memo` keeps f(x') (goal frame): the next step's f(x), so that a step costs one evaluation of f.
  void compute_step(const Eigen::Ref<const Eigen::VectorXd>& s_G, double dt, Eigen::Ref<Eigen::VectorXd> next_G,
                    Eigen::Ref<Eigen::VectorXd> memo, bool memo_valid) const noexcept override;

 private:
  std::unique_ptr<MotionModel> f_;
  double gain_, fd_step_;
  Eigen::VectorXd zero_;  // f_ is queried in the goal frame: a goal of zeros
};

//! The stated gain rule: K = factor x the median over the demos' moving samples of |xdot| / |x - goal|
//! (1/s: how fast the demonstrations close in on the goal), so that the velocity joins f's flow `factor`
//! times faster than the motion itself converges.
[[nodiscard]] double stable_ds2_gain(const Demonstrations& demos, const Eigen::Ref<const Eigen::VectorXd>& goal,
                                     double factor = 10.0);

//! The stable-ds2 model around an already learnt velocity model f (a stable-ds1 of the same demonstrations,
//! e.g. one a benchmark also reports): what `learn_model("stable-ds2", ...)` builds around the stable-ds1 it
//! learns with the same settings, without learning it again. `report` (may be null) gets the gain.
[[nodiscard]] std::unique_ptr<StableDs2Model> stable_ds2_around(const Demonstrations& demos,
                                                                std::unique_ptr<MotionModel> f,
                                                                LearnReport* report = nullptr);

}  // namespace lspbd
