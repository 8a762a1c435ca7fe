#include "lspbd/reproduce/modulation.hpp"

#include <Eigen/Geometry>  // cross
#include <Eigen/LU>        // the 3 x 3 inverse
#include <algorithm>
#include <cmath>

namespace lspbd {
using Eigen::Vector3d;

namespace {
// Obstacles that get a shared reference point when they overlap; beyond these each keeps its own centre
// (the pair search is O(n^2) per cycle).
constexpr int kSharedReferenceCap = 16;

// A point inside both inflated obstacles, if the segment between their reference points crosses their
// intersection: the minimum of max(d_a, d_b) - margin along it (a convex function of the segment's
// parameter: both distances are convex), by golden-section search.
bool shared_reference(const Obstacle& a, const Obstacle& b, double margin, Vector3d& out) noexcept {
  const Vector3d pa = reference_point(a), pb = reference_point(b);
  if ((pa - pb).norm() > bounding_radius(a) + bounding_radius(b) + 2 * margin) return false;  // cannot meet
  auto depth = [&](double t) {
    const Vector3d p = pa + t * (pb - pa);
    return std::max(signed_distance(a, p), signed_distance(b, p)) - margin;
  };
  constexpr double g = 0.6180339887498949;
  double lo = 0, hi = 1, t1 = hi - g * (hi - lo), t2 = lo + g * (hi - lo), f1 = depth(t1), f2 = depth(t2);
  for (int i = 0; i < 40; ++i) {
    if (f1 < f2) {
      hi = t2, t2 = t1, f2 = f1, t1 = hi - g * (hi - lo), f1 = depth(t1);
    } else {
      lo = t1, t1 = t2, f1 = f2, t2 = lo + g * (hi - lo), f2 = depth(t2);
    }
  }
  const double t = 0.5 * (lo + hi);
  if (depth(t) >= 0) return false;
  out = pa + t * (pb - pa);
  return true;
}

// E D E^-1 u without forming E (KZB 2012 with Huber 2019's basis E = [r, e_1, e_2], e_i orthonormal and
// orthogonal to n): u = c r + t with t in the tangent plane and c = n.u / n.r, so M u = l_r c r + l_e t.
Vector3d modulate_one(const Vector3d& u, const Vector3d& n, Vector3d r, ModulationEigenvalues l,
                      bool tail_effect) noexcept {
  double nr = n.dot(r);
  if (!(nr > 1e-9)) r = n, nr = 1.0;  // r . n > 0 outside a star-shaped obstacle; guard round-off at a corner
  const double c = n.dot(u) / nr;
  if (!tail_effect && c > 0) l.reference = 1.0;  // moving away: no slowing along r (Huber 2019 tail effect)
  return (l.reference * c) * r + l.tangent * (u - c * r);
}
}  // namespace

ModulationEigenvalues modulation_eigenvalues(double gamma, double reactivity) noexcept {
  const double delta = gamma <= 1 ? 1.0 : std::pow(gamma, -1.0 / reactivity);  // 1 / Gamma^(1/rho)
  return {1.0 - delta, 1.0 + delta};
}

ModulationResult modulate(const Eigen::Ref<const Vector3d>& x_in, Eigen::Ref<Vector3d> v,
                          const std::vector<Obstacle>& obstacles, const ModulationParams& p,
                          double max_speed) noexcept {
  ModulationResult res;
  const int count = static_cast<int>(obstacles.size());
  if (count == 0) return res;
  const Vector3d x = x_in;
  const double m = p.margin;

  // Reference points: each obstacle's centre, or a point shared with an overlapping obstacle (Huber 2019:
  // the union is then star-shaped about it, so the flow slides out of the crevice between them).
  Vector3d shared[kSharedReferenceCap];
  bool has_shared[kSharedReferenceCap] = {};
  const int paired = std::min(count, kSharedReferenceCap);
  for (int i = 0; i < paired; ++i)
    for (int j = i + 1; j < paired; ++j) {
      if (has_shared[i] && has_shared[j]) continue;
      Vector3d q;
      if (!shared_reference(obstacles[i], obstacles[j], m, q)) continue;
      if (!has_shared[i]) shared[i] = q, has_shared[i] = true;  // the first overlap found wins
      if (!has_shared[j]) shared[j] = q, has_shared[j] = true;
    }
  auto reference = [&](int k) { return k < paired && has_shared[k] ? shared[k] : reference_point(obstacles[k]); };
  auto direction = [&](int k) {  // unit reference direction r(x), from the reference point to x
    const Vector3d d = x - reference(k);
    const double len = d.norm();
    return len > 0 ? Vector3d(d / len) : distance_gradient(obstacles[k], x);
  };

  for (int k = 0; k < count; ++k) {
    const double g = distance_gamma(obstacles[k], x, m);
    if (g < res.gamma || res.nearest < 0) res.gamma = g, res.nearest = k;
  }
  const Obstacle& near = obstacles[res.nearest];
  const Vector3d n_near = distance_gradient(near, x);

  if (!(res.gamma > 1)) {
    // Inside the inflated obstacle (it moved onto x): leave along its normal, faster than it approaches.
    res.inside = true;
    double s = v.norm() + std::max(n_near.dot(near.velocity), 0.0);
    if (max_speed > 0) s = std::min(s, max_speed);
    v = s * n_near;
    return res;
  }

  // Weights ((G_min - 1) / (G_k - 1))^2, normalised: the reference implementation's 1/(G - 1)^2 without
  // its overflow near a surface. The obstacles' velocities are averaged with them.
  double wsum = 0;
  Vector3d v_obs = Vector3d::Zero();
  for (int k = 0; k < count; ++k) {
    const double w = count == 1 ? 1.0 : std::pow((res.gamma - 1) / (distance_gamma(obstacles[k], x, m) - 1), 2);
    wsum += w;
    v_obs += w * obstacles[k].velocity;
  }
  v_obs /= wsum;
  const Vector3d u = v - v_obs;  // the velocity relative to the obstacles (KZB 2012, moving obstacles)
  const double u_len = u.norm();
  Vector3d out = v;
  if (u_len > 0) {
    if (count == 1) {
      out =
          modulate_one(u, n_near, direction(0), modulation_eigenvalues(res.gamma, p.reactivity), p.tail_effect) + v_obs;
    } else {
      // Each obstacle's modulated relative velocity; their directions averaged on the unit sphere about
      // u's (a weighted sum of their tangent vectors of angle length at u), their magnitudes averaged.
      const Vector3d u_hat = u / u_len;
      Vector3d kappa = Vector3d::Zero();
      double magnitude = 0;
      for (int k = 0; k < count; ++k) {
        const double g = distance_gamma(obstacles[k], x, m);
        const double w = std::pow((res.gamma - 1) / (g - 1), 2) / wsum;
        const Vector3d uk = modulate_one(u, distance_gradient(obstacles[k], x), direction(k),
                                         modulation_eigenvalues(g, p.reactivity), p.tail_effect);
        const double len = uk.norm();
        magnitude += w * len;
        if (len == 0) continue;
        const Vector3d dk = uk / len;
        const double cosine = std::clamp(dk.dot(u_hat), -1.0, 1.0);
        const Vector3d t = dk - cosine * u_hat;
        const double t_len = t.norm();
        if (t_len > 1e-15) kappa += (w * std::acos(cosine) / t_len) * t;
      }
      const double angle = kappa.norm();
      const Vector3d dir = angle > 0 ? Vector3d(std::cos(angle) * u_hat + (std::sin(angle) / angle) * kappa) : u_hat;
      out = magnitude * dir + v_obs;
    }
  }
  if (max_speed > 0 && n_near.dot(near.velocity) > 0) {
    // An approaching obstacle: a too-fast result keeps its normal part and gives up tangential speed, so the
    // speed limit does not slow the escape (the plain clamp after this finds nothing left to shorten).
    const double speed = out.norm();
    if (speed > max_speed) {
      res.speed_limited = true;
      const Vector3d normal = n_near.dot(out) * n_near, tangent = out - normal;
      const double nl = normal.norm(), tl = tangent.norm();
      if (nl >= max_speed || tl == 0) {
        out = normal * (max_speed / std::max(nl, 1e-300));
      } else {
        out = normal + tangent * (std::sqrt(max_speed * max_speed - nl * nl) / tl);
      }
    }
  }
  if (out.allFinite()) v = out;
  return res;
}

Eigen::Matrix3d modulation_matrix(const Vector3d& x, const Obstacle& obstacle, const ModulationParams& p,
                                  const Vector3d& reference) {
  const Vector3d n = distance_gradient(obstacle, x);
  // An orthonormal basis of the tangent plane (orthogonal to n).
  const Vector3d a = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d e1 = (a - a.dot(n) * n).normalized(), e2 = n.cross(e1);
  Eigen::Matrix3d E;
  E.col(0) = (x - reference).normalized();
  E.col(1) = e1;
  E.col(2) = e2;
  const ModulationEigenvalues l = modulation_eigenvalues(distance_gamma(obstacle, x, p.margin), p.reactivity);
  const Eigen::Vector3d D(l.reference, l.tangent, l.tangent);
  return E * D.asDiagonal() * E.inverse();
}

const char* to_string(Barrier barrier) noexcept {
  switch (barrier) {
    case Barrier::Clear: return "clear";
    case Barrier::Slid: return "slid";
    case Barrier::Held: return "held";
  }
  return "?";
}

Barrier keep_outside(const Eigen::Ref<const Vector3d>& from, Eigen::Ref<Vector3d> x,
                     const std::vector<Obstacle>& obstacles, double margin, double dt) noexcept {
  // Each obstacle where it is at the step's end: its distance at x is the static one at x - velocity dt.
  auto end_distance = [&](const Obstacle& o, const Vector3d& p) { return signed_distance(o, Vector3d(p - o.velocity * dt)); };
  // A hair beyond the surface, so that rounding does not leave a projected end a bit inside.
  const double hair = 1e-9 * std::max(margin, 1e-9 * (1 + from.norm()));
  constexpr int kPasses = 8;
  bool moved = false;
  for (int pass = 0; pass <= kPasses; ++pass) {  // the last pass only checks
    const Obstacle* worst = nullptr;
    double worst_violation = 0;
    for (const Obstacle& o : obstacles) {
      // `from` inside it already (it came onto the motion faster than the motion may move): the modulation's
      // escape along its normal, within the speed limit, is the answer, not a jump out.
      if (signed_distance(o, from) < margin) continue;
      const double violation = margin - end_distance(o, x);
      if (violation > worst_violation) worst_violation = violation, worst = &o;
    }
    if (!worst) return moved ? Barrier::Slid : Barrier::Clear;
    if (pass == kPasses) break;
    const Vector3d n = distance_gradient(*worst, Vector3d(x - worst->velocity * dt));
    x += (worst_violation + hair) * n;
    moved = true;
    if (!x.allFinite()) break;
  }
  x = from;
  return Barrier::Held;
}

}  // namespace lspbd
