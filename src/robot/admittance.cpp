#include "lspbd/robot/admittance.hpp"

#include <cmath>

#include "lspbd/core/error.hpp"

namespace lspbd::robot {

Admittance::Admittance(const AdmittanceParams& p) : p_(p) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(p.mass > 0) || !(p.damping > 0) || !(p.stiffness >= 0) || !(p.threshold >= 0) || !(p.max_offset > 0) ||
      !finite(p.mass) || !finite(p.damping) || !finite(p.stiffness) || !finite(p.threshold) || !finite(p.max_offset))
    throw InvalidArgument("admittance: mass and damping must be > 0, stiffness and threshold >= 0, max offset > 0");
}

Eigen::Vector3d Admittance::effective_force(const Eigen::Vector3d& F) const noexcept {
  const double f = F.norm();
  if (!(f > p_.threshold)) return Eigen::Vector3d::Zero();
  return F * ((f - p_.threshold) / f);
}

void Admittance::step(const Eigen::Vector3d& F, double dt) noexcept {
  const Eigen::Vector3d a = (effective_force(F) - p_.damping * v_ - p_.stiffness * x_) / p_.mass;
  v_ += a * dt;
  x_ += v_ * dt;
  const double r = x_.norm();
  if (r > p_.max_offset) {
    x_ *= p_.max_offset / r;
    v_ -= v_.dot(x_ / p_.max_offset) * (x_ / p_.max_offset) * (v_.dot(x_) > 0 ? 1.0 : 0.0);  // stop outward
  }
}

}  // namespace lspbd::robot
