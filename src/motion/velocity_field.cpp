#include "lspbd/motion/velocity_field.hpp"

#include <cmath>
#include <cstring>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"

namespace lspbd {
using detail::cat;

const char* to_string(VelocityFieldMode mode) noexcept {
  return mode == VelocityFieldMode::Radial ? "radial" : "per-axis";
}

VelocityFieldMode velocity_field_mode_from_string(const char* name) {
  if (std::strcmp(name, "radial") == 0) return VelocityFieldMode::Radial;
  if (std::strcmp(name, "per-axis") == 0) return VelocityFieldMode::PerAxis;
  throw InvalidArgument(cat("velocity field mode '", name, "' is not one of radial, per-axis"));
}

VelocityField::VelocityField(const VelocityFieldParams& params, Eigen::Index dim)
    : params_(params), k_(Eigen::VectorXd::Zero(dim)) {
  if (!(std::isfinite(params.radius) && params.radius >= 0))
    throw InvalidArgument(cat("velocity field: radius must be a finite number >= 0, got ", params.radius));
  if (!(std::isfinite(params.min_rate) && params.min_rate >= 0))
    throw InvalidArgument(cat("velocity field: min_rate must be a finite number >= 0, got ", params.min_rate));
}

bool VelocityField::update(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v_in,
                           const Eigen::Ref<const Eigen::VectorXd>& goal) noexcept {
  if (active_ || !enabled()) return active_;
  const double r = (x - goal).norm();
  if (!(r < params_.radius)) return false;
  // Eq. 10, radial reading: the scalar gain that keeps the speed continuous; negative, so V points inward.
  // A non-finite entry velocity (a broken model) is replaced by the floor rather than propagated.
  double rate = r > 0 ? v_in.norm() / r : 0.0;
  if (!std::isfinite(rate)) rate = 0.0;
  const double k_radial = -std::max(rate, params_.min_rate);
  k_.setConstant(k_radial);
  fell_back_ = false;
  if (params_.mode == VelocityFieldMode::PerAxis) {
    for (Eigen::Index j = 0; j < k_.size(); ++j) {
      const double e = x(j) - goal(j);
      const double kj = v_in(j) / e;  // eq. 10 per axis
      // Usable only if finite and convergent (k_j < 0: the axis already moves toward the goal).
      if (std::isfinite(kj) && kj < 0) {
        k_(j) = std::min(kj, -params_.min_rate);
      } else {
        if (e != 0) fell_back_ = true;  // an axis already at the goal stays there under any gain
        k_(j) = k_radial;
      }
    }
  }
  active_ = true;
  return true;
}

void VelocityField::advance(Eigen::Ref<Eigen::VectorXd> x, Eigen::Ref<Eigen::VectorXd> v,
                            const Eigen::Ref<const Eigen::VectorXd>& goal, double dt) const noexcept {
  x = goal.array() + (k_.array() * dt).exp() * (x - goal).array();
  velocity(x, goal, v);
}

void VelocityField::velocity(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& goal,
                             Eigen::Ref<Eigen::VectorXd> v) const noexcept {
  v = k_.array() * (x - goal).array();  // eq. 9
}

}  // namespace lspbd
