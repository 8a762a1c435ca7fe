#pragma once
// The force control loop (paper section 2, Fig. 1): when the external force at the wrist exceeds a
// threshold, the desired position is corrected along it by an admittance
//   M a_c + D v_c + K x_c = F_ext - deadband,
// so that the arm yields instead of pushing; when the force is gone, x_c decays back to zero.
#include <Eigen/Core>

namespace lspbd::robot {

struct AdmittanceParams {
  double mass = 2.0;         //!< M, kg: the apparent inertia of the correction
  double damping = 120.0;    //!< D, N s/m
  double stiffness = 250.0;  //!< K, N/m: pulls the correction back (D above 2 sqrt(M K) = 45: no overshoot)
  double threshold = 8.0;    //!< N: forces below this are ignored; above, only the excess acts (the deadband)
  double max_offset = 0.25;  //!< m: the correction is kept within this distance
};

class Admittance {
 public:
  Admittance() = default;
  //! Throws InvalidArgument unless mass, damping > 0 and stiffness, threshold >= 0, max_offset > 0.
  explicit Admittance(const AdmittanceParams& params);

  void reset() noexcept {
    x_.setZero();
    v_.setZero();
  }
  //! Advances by dt under the external force F (N, base frame): semi-implicit Euler. No allocation.
  void step(const Eigen::Vector3d& F, double dt) noexcept;

  [[nodiscard]] const Eigen::Vector3d& offset() const noexcept { return x_; }    //!< x_c, m
  [[nodiscard]] const Eigen::Vector3d& velocity() const noexcept { return v_; }  //!< v_c, m/s
  [[nodiscard]] const AdmittanceParams& params() const noexcept { return p_; }
  //! F - deadband: zero below the threshold, the force shortened by the threshold above it.
  [[nodiscard]] Eigen::Vector3d effective_force(const Eigen::Vector3d& F) const noexcept;

 private:
  AdmittanceParams p_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero(), v_ = Eigen::Vector3d::Zero();
};

}  // namespace lspbd::robot
