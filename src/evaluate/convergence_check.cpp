#include "lspbd/evaluate/convergence_check.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/detail/format.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/parallel.hpp"
#include "lspbd/reproduce/reproduction.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::VectorXd;

namespace {

// Two unit vectors orthogonal to `axis` and to each other (n >= 2; for n = 2 the second is unused).
void ring_basis(const VectorXd& axis, VectorXd& u, VectorXd& w) {
  const Index n = axis.size();
  const VectorXd a = axis.norm() > 0 ? VectorXd(axis.normalized()) : VectorXd(VectorXd::Unit(n, 0));
  u = VectorXd::Zero(n);
  w = VectorXd::Zero(n);
  if (n == 2) {
    u << -a(1), a(0);
    return;
  }
  // Gram-Schmidt on the coordinate axes least aligned with a.
  Index first = 0;
  a.cwiseAbs().minCoeff(&first);
  u = VectorXd::Unit(n, first) - a(first) * a;
  u.normalize();
  for (Index j = 0; j < n; ++j) {
    w = VectorXd::Unit(n, j) - a(j) * a - u(j) * u;
    if (w.norm() > 0.5) break;
  }
  w.normalize();
}

}  // namespace

int ConvergenceCheck::failed() const noexcept {
  int n = 0;
  for (const auto& s : starts) n += s.status != Status::Converged;
  return n;
}

std::vector<std::string> ConvergenceCheck::warnings() const {
  std::vector<std::string> out;
  for (const auto& s : starts) {
    if (s.status == Status::Converged) continue;
    std::ostringstream p;
    for (Index j = 0; j < s.start.size(); ++j) p << (j ? ", " : "") << s.start(j);
    out.push_back(cat(s.label, " at (", p.str(), "): ", to_string(s.status), " ", s.final_error, " from the goal"));
  }
  return out;
}

ConvergenceCheck check_convergence(const MotionModel& model, const Demonstrations& demos,
                                   const ConvergenceCheckOptions& o) {
  demos.validate();
  if (demos.dim() != model.dim())
    throw InvalidArgument(cat("convergence check: demos of ", demos.dim(), " dimensions for a model of ", model.dim()));
  if (o.ring_points < 0 || !(o.ring_radius_share >= 0) || !std::isfinite(o.ring_radius_share))
    throw InvalidArgument("convergence check: ring_points must be >= 0 and ring_radius_share a finite number >= 0");
  (void)resolve(model, o.reproduction);  // bad reproduction options fail here, once
  const VectorXd goal = o.reproduction.goal ? *o.reproduction.goal : model.goal();
  ConvergenceCheck check;
  for (const auto& d : demos.demos) {
    const VectorXd start = d.x.row(0).transpose();
    check.starts.push_back({cat("demo ", d.id, " start"), start});
    const VectorXd axis = start - goal;
    const double radius = o.ring_radius_share * axis.norm();
    if (o.ring_points == 0 || !(radius > 0)) continue;
    VectorXd u, w;
    ring_basis(axis, u, w);
    for (int k = 0; k < o.ring_points; ++k) {
      const double phi = 2 * std::numbers::pi * k / o.ring_points;
      // 2-D: the circle around the start (u is normal to the axis, the axis itself the second direction).
      const VectorXd dir = model.dim() == 2 ? VectorXd(std::cos(phi) * u + std::sin(phi) * axis.normalized())
                                            : VectorXd(std::cos(phi) * u + std::sin(phi) * w);
      check.starts.push_back({cat("demo ", d.id, " ring ", k + 1, "/", o.ring_points), start + radius * dir});
    }
  }
  parallel_for(static_cast<int>(check.starts.size()), o.threads, [&](int i) {
    StartCheck& s = check.starts[static_cast<size_t>(i)];
    const Reproduction r = reproduce(model, s.start, o.reproduction);
    s.status = r.status;
    s.final_error = r.final_error;
  });
  return check;
}

}  // namespace lspbd
