#include "lspbd/learn/clf.hpp"

#include <LBFGS.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cassert>
#include <cmath>
#include <random>

#include "core/detail/format.hpp"
#include "learn/detail/clf_objective.hpp"
#include "learn/detail/nelder_mead.hpp"
#include "lspbd/core/error.hpp"
#include "lspbd/core/limits.hpp"
#include "lspbd/core/parallel.hpp"

namespace lspbd {
using detail::cat;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

Wsaqf::Wsaqf(MatrixXd P0, std::vector<MatrixXd> P, std::vector<VectorXd> mu, double scale)
    : P0_(std::move(P0)), P_(std::move(P)), mu_(std::move(mu)), scale_(scale) {
  const Index d = P0_.rows();
  if (d < 1 || P0_.cols() != d || d > kMaxStateDim) throw InvalidArgument("CLF: P0 must be square, 1 to 64 rows");
  if (!(scale_ > 0) || !std::isfinite(scale_)) throw InvalidArgument(cat("CLF: scale must be > 0, got ", scale_));
  if (P_.size() != mu_.size() || P_.size() > static_cast<size_t>(kMaxClfTerms))
    throw InvalidArgument(
        cat("CLF: ", P_.size(), " matrices for ", mu_.size(), " centres (at most ", kMaxClfTerms, ")"));
  auto symmetric = [](const MatrixXd& M) {
    return (M - M.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1 + M.cwiseAbs().maxCoeff());
  };
  if (!P0_.allFinite() || !symmetric(P0_) || Eigen::SelfAdjointEigenSolver<MatrixXd>(P0_).eigenvalues()(0) <= 0)
    throw InvalidArgument("CLF: P0 must be symmetric positive definite");
  for (size_t l = 0; l < P_.size(); ++l) {
    if (P_[l].rows() != d || P_[l].cols() != d || mu_[l].size() != d || !P_[l].allFinite() || !mu_[l].allFinite() ||
        !symmetric(P_[l]))
      throw InvalidArgument(
          cat("CLF: term ", l, " has a matrix or centre of the wrong size, not symmetric, or non-finite"));
  }
}

double Wsaqf::value_gradient(const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> grad) const noexcept {
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;  // on the stack
  assert(x.size() == dim() && grad.size() == dim());
  const Index d = dim();
  Vec xn(d), Px(d), Pmu(d), g(d);
  xn = x / scale_;
  Px.noalias() = P0_ * xn;
  double v = xn.dot(Px);
  g = 2 * Px;
  for (size_t l = 0; l < P_.size(); ++l) {
    Px.noalias() = P_[l] * xn;
    Pmu.noalias() = P_[l] * mu_[l];
    const double q = xn.dot(Px) - xn.dot(Pmu);  // x^T P_l (x - mu_l), P_l symmetric
    if (q > 0) {
      v += q * q;
      g += (2 * q) * (2 * Px - Pmu);  // grad q = P_l (x - mu_l) + P_l x
    }
  }
  grad = g / scale_;  // chain rule: x_n = x / scale
  return v;
}

double Wsaqf::value_gradient_hessian(const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& w,
                                     Eigen::Ref<VectorXd> grad, Eigen::Ref<VectorXd> hess_w) const noexcept {
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;  // on the stack
  assert(x.size() == dim() && w.size() == dim() && grad.size() == dim() && hess_w.size() == dim());
  const Index d = dim();
  Vec xn(d), wn(d), Px(d), Pw(d), Pmu(d), gq(d), g(d), h(d);
  xn = x / scale_;
  wn = w / scale_;
  Px.noalias() = P0_ * xn;
  Pw.noalias() = P0_ * wn;
  double v = xn.dot(Px);
  g = 2 * Px;
  h = 2 * Pw;  // the Hessian of x^T P0 x is 2 P0
  for (size_t l = 0; l < P_.size(); ++l) {
    Px.noalias() = P_[l] * xn;
    Pmu.noalias() = P_[l] * mu_[l];
    const double q = xn.dot(Px) - xn.dot(Pmu);
    if (q > 0) {
      v += q * q;
      gq = 2 * Px - Pmu;  // grad q
      g += (2 * q) * gq;
      // Hessian of q^2: 2 grad q grad q^T + 2 q Hess q, with Hess q = 2 P_l.
      Pw.noalias() = P_[l] * wn;
      h += (2 * gq.dot(wn)) * gq + (4 * q) * Pw;
    }
  }
  grad = g / scale_;    // chain rule: x_n = x / scale
  hess_w = h / scale_;  // (Hessian_n / scale^2) w = Hessian_n (w / scale) / scale
  return v;
}

namespace {

// theta -> the WSAQF (clf_objective.hpp: P0 = L0 L0^T trace-normalised plus a ridge, P_l = L_l L_l^T). P0's
// conditioning is bounded (kClfP0Floor): the objective scores V = x_k^2 as well as any V when the
// demonstrations move monotonically along x_k (its gradient never opposes them), but such a V is flat across
// the other directions: the correction then pushes only along x_k and, stepped in discrete time, chatters
// across V's valley instead of closing the remaining distance.
Wsaqf decode(const VectorXd& th, const detail::ClfLayout& lay, double scale) {
  detail::ClfParams p = detail::clf_params(th, lay);
  return Wsaqf(std::move(p.P0), std::move(p.P), std::move(p.mu), scale);
}

// The best point any evaluation reached (a line search may end on a worse one, or throw).
struct BestSeen {
  double value = INFINITY;
  VectorXd x;
  void offer(double v, const VectorXd& at) {
    if (v < value) value = v, x = at;
  }
};

// The asymmetric terms within the options' bounds (ClfFitOptions::max_centre, max_steepness; 0: unbounded).
bool within_bounds(const Wsaqf& V, const ClfFitOptions& o) {
  if (V.terms() == 0 || (o.max_centre <= 0 && o.max_steepness <= 0)) return true;
  const double p0 = Eigen::SelfAdjointEigenSolver<MatrixXd>(V.P0()).eigenvalues().maxCoeff();
  for (int l = 0; l < V.terms(); ++l) {
    const auto i = static_cast<size_t>(l);
    if (o.max_centre > 0 && !(V.mu()[i].norm() <= o.max_centre)) return false;
    if (o.max_steepness > 0 &&
        !(Eigen::SelfAdjointEigenSolver<MatrixXd>(V.P()[i]).eigenvalues().maxCoeff() <= o.max_steepness * p0))
      return false;
  }
  return true;
}

// V increases along every ray from the goal (grad V(r u) . u > 0) on the rays through the samples and 256 random
// ones, at radii from 1% to 150% of the data's reach (X is normalised by it): then V has no stationary point
// but the goal there. A WSAQF's asymmetric terms can make a second minimum; this check finds it where the
// motion will pass.
bool radially_increasing(const Wsaqf& V, const MatrixXd& X, unsigned seed) {
  const Index k = X.cols();
  VectorXd g(k), u(k), p(k);
  std::normal_distribution<double> nd(0.0, 1.0);
  auto ray = [&](const VectorXd& dir) {
    for (int j = 1; j <= 150; ++j) {
      p = (0.01 * j) * dir;
      (void)V.value_gradient(p, g);
      if (!(g.dot(dir) > 0)) return false;
    }
    return true;
  };
  for (Index i = 0; i < X.rows(); ++i) {
    const double r = X.row(i).norm();
    if (r > 0 && !ray(X.row(i).transpose() / r)) return false;
  }
  std::mt19937_64 own(seed);  // a stream of its own: the fit's draws do not depend on this check's
  for (int t = 0; t < 256; ++t) {
    for (Index j = 0; j < k; ++j) u(j) = nd(own);
    if (u.norm() > 0 && !ray(u / u.norm())) return false;
  }
  return true;
}

// A restart's V as a candidate: within the bounds, and increasing along the rays from the goal.
bool usable(const Wsaqf& V, const MatrixXd& X, const ClfFitOptions& o, int L) {
  return L == 0 || (within_bounds(V, o) && radially_increasing(V, X, o.seed * 7919u + static_cast<unsigned>(L)));
}

}  // namespace

ClfFit fit_clf(const Eigen::Ref<const MatrixXd>& X_G, const Eigen::Ref<const MatrixXd>& Xdot, const ClfFitOptions& o) {
  if (X_G.rows() != Xdot.rows() || X_G.cols() != Xdot.cols() || X_G.cols() < 1)
    throw InvalidArgument(cat("CLF: positions ", X_G.rows(), "x", X_G.cols(), " and velocities ", Xdot.rows(), "x",
                              Xdot.cols(), " must have the same shape"));
  if (!X_G.allFinite() || !Xdot.allFinite()) throw InvalidArgument("CLF: the data have a NaN or infinite value");
  if (o.min_terms < 0 || o.max_terms < o.min_terms || o.max_terms > kMaxClfTerms || o.restarts < 1 ||
      o.max_samples < 1 || o.max_evaluations < 1)
    throw InvalidArgument(
        cat("CLF: need 0 <= min_terms <= max_terms <= ", kMaxClfTerms, " and restarts, evaluations >= 1"));
  const Index d = X_G.cols();
  const double scale = X_G.rowwise().norm().maxCoeff();
  if (!(scale > 0)) throw InvalidArgument("CLF: every sample is at the goal");
  // Samples at the goal or at rest say nothing about the direction of descent.
  std::vector<Index> moving;
  for (Index i = 0; i < X_G.rows(); ++i)
    if (X_G.row(i).norm() > 1e-3 * scale && Xdot.row(i).norm() > 0) moving.push_back(i);
  if (moving.empty()) throw InvalidArgument("CLF: no sample is both away from the goal and moving");
  // The objective is a mean over samples; an evenly spaced subset of at most max_samples keeps its shape.
  std::vector<Index> used;
  const size_t every = (moving.size() + static_cast<size_t>(o.max_samples) - 1) / static_cast<size_t>(o.max_samples);
  for (size_t i = 0; i < moving.size(); i += std::max<size_t>(every, 1)) used.push_back(moving[i]);
  // The fit runs on the directions the demonstrations span (kUnspannedShare). Along one they barely move,
  // V = x_k^2 scores as well as any: its gradient is orthogonal to every demonstrated velocity, which the
  // objective barely penalises, and such a V gives the correction no grip on the motion (the paper task's
  // held height took 96% of P0 and the reproductions stalled). There V gets a plain quadratic instead.
  // On a grid of 2^-32 of the reach: the same recording in millimetres and in metres differs by rounding
  // (x / 1000 is not exact), which the simplex's many comparisons can turn into another minimum; on the grid
  // both are the same numbers (the grid is far below any recording's precision).
  auto on_grid = [](MatrixXd m) {
    constexpr double kGrid = 4294967296.0;  // 2^32
    return MatrixXd((m.array() * kGrid).round() / kGrid);
  };
  const MatrixXd X_all = on_grid(X_G(used, Eigen::all) / scale);
  Eigen::JacobiSVD<MatrixXd> svd(X_all, Eigen::ComputeThinV);
  const VectorXd& sv = svd.singularValues();
  Index k = 0;
  while (k < d && sv(k) > kUnspannedShare * sv(0)) ++k;
  // d x k, orthonormal; all directions spanned: the data's own axes, as without the projection.
  const MatrixXd B = k == d ? MatrixXd::Identity(d, d) : MatrixXd(svd.matrixV().leftCols(k));
  const MatrixXd X = X_all * B;
  MatrixXd U = Xdot(used, Eigen::all) * B;
  for (Index i = 0; i < U.rows(); ++i) {
    const double un = U.row(i).norm();
    if (un > 0) U.row(i) /= un;
  }
  U = on_grid(U);
  const Index n = X.rows();
  // The fitted k-dimensional function, as a d-dimensional one: P -> B P B^T, mu -> B mu, and P0 the mean of
  // its eigenvalues on the directions left out.
  auto embed = [&](const Wsaqf& Vk, double sc) {
    if (k == d) return Wsaqf(Vk.P0(), Vk.P(), Vk.mu(), sc);
    std::vector<MatrixXd> P;
    std::vector<VectorXd> mu;
    for (size_t l = 0; l < Vk.P().size(); ++l) {
      P.push_back(B * Vk.P()[l] * B.transpose());
      mu.push_back(B * Vk.mu()[l]);
    }
    const MatrixXd P0 = B * Vk.P0() * B.transpose() +
                        (Vk.P0().trace() / static_cast<double>(k)) * (MatrixXd::Identity(d, d) - B * B.transpose());
    return Wsaqf((P0 + P0.transpose()) / 2, std::move(P), std::move(mu), sc);
  };

  auto psi_of = [&](const Wsaqf& V, Index i, VectorXd& g) {
    (void)V.value_gradient(X.row(i).transpose() * 1.0, g);  // scale 1 in the fit
    const double gn = g.norm();
    return gn > 0 ? g.dot(U.row(i).transpose()) / gn : 0.0;
  };
  ClfFit best;
  bool have = false;
  std::mt19937_64 rng(o.seed);
  for (int L = o.min_terms; L <= o.max_terms; ++L) {
    const detail::ClfLayout lay{k, L};
    // Every start drawn first, in the order a sequential loop would draw them (L = 0 has no random part).
    const int starts = L == 0 ? 1 : o.restarts;
    std::vector<VectorXd> th0(static_cast<size_t>(starts));
    for (int r = 0; r < starts; ++r) {
      VectorXd th = VectorXd::Zero(lay.size());
      Index t0 = 0;
      for (Index i = 0; i < lay.d; ++i)
        for (Index j = 0; j <= i; ++j) th(t0++) = i == j ? 1.0 : 0.0;  // P0 = I
      std::normal_distribution<double> nd(0.0, 0.5);
      std::uniform_int_distribution<Index> pick(0, n - 1);
      Index off = lay.tri();
      for (int l = 0; l < L; ++l) {
        for (Index t = 0; t < lay.tri(); ++t) th(off + t) = nd(rng);
        off += lay.tri();
        th.segment(off, k) = X.row(pick(rng)).transpose();  // centres start on the data
        off += k;
      }
      th0[static_cast<size_t>(r)] = std::move(th);
    }
    // The starts are independent searches: in parallel, each into its own slot.
    std::vector<double> J(static_cast<size_t>(starts), INFINITY);
    std::vector<VectorXd> found(static_cast<size_t>(starts));
    parallel_for(starts, o.threads, [&](int r) {
      const VectorXd& th = th0[static_cast<size_t>(r)];
      if (o.solver == ClfSolver::NelderMead) {
        detail::ClfValueWork ws;
        auto value = [&](const VectorXd& t) { return detail::clf_value(t, lay, X, U, o.w, ws); };
        const auto res = detail::nelder_mead(value, th, 0.3, o.max_evaluations);
        J[static_cast<size_t>(r)] = res.value, found[static_cast<size_t>(r)] = res.x;
        return;
      }
      // L-BFGS on the analytic gradient; the objective's gradient jumps where a term switches on, so the
      // line search may give up: the best point seen stands.
      BestSeen seen;
      int evaluations = 0;
      auto f = [&](const VectorXd& x, VectorXd& grad) {
        if (++evaluations > o.max_evaluations) {  // the budget as Nelder-Mead's: the search stops here
          grad.setZero();
          return seen.value;
        }
        const double v = detail::clf_objective(x, lay, X, U, o.w, &grad);
        seen.offer(v, x);
        return v;
      };
      LBFGSpp::LBFGSParam<double> param;
      param.epsilon = 1e-8;
      param.max_iterations = 500;
      LBFGSpp::LBFGSSolver<double> solver(param);
      VectorXd x = th;
      double fx = 0;
      try {
        (void)solver.minimize(f, x, fx);
      } catch (const std::exception&) {  // a failed line search: keep the best point seen
      }
      J[static_cast<size_t>(r)] = seen.value, found[static_cast<size_t>(r)] = seen.x;
    });
    double best_J = INFINITY;
    VectorXd best_th;
    for (int r = 0; r < starts; ++r)  // the first of equal values, as the sequential loop chose
      if (J[static_cast<size_t>(r)] < best_J && usable(decode(found[static_cast<size_t>(r)], lay, 1.0), X, o, L))
        best_J = J[static_cast<size_t>(r)], best_th = found[static_cast<size_t>(r)];
    if (best_th.size() == 0) {  // every restart beyond the bounds or not increasing: no candidate at this L
      best.tried.push_back(1.0);
      continue;
    }
    const Wsaqf V = decode(best_th, lay, 1.0);
    VectorXd g(k);
    int violated = 0;
    for (Index i = 0; i < n; ++i)
      if (psi_of(V, i, g) > 0) ++violated;
    const double share = static_cast<double>(violated) / static_cast<double>(n);
    best.tried.push_back(share);
    // A V with a minimum of its own away from the goal traps every motion that goes down it there, whatever the
    // correction does (it asks for a descent V has none of): such an L is no candidate (L = 0, a positive
    // definite quadratic, always is).
    if (!have || share < best.violated_share) {
      have = true;
      best.violated_share = share;
      best.clf = embed(decode(best_th, lay, 1.0), scale);
    }
    if (share == 0) break;  // more terms cannot do better, and ties go to the smaller L
  }
  best.samples = static_cast<int>(n);
  // The share on every moving sample, not only the fitting subset (and in all d dimensions).
  if (used.size() < moving.size() || k < d) {
    VectorXd g(d);
    int violated = 0;
    for (Index i : moving)
      if ((void)best.clf.value_gradient(X_G.row(i).transpose(), g), g.dot(Xdot.row(i).transpose()) > 0) ++violated;
    best.violated_share = static_cast<double>(violated) / static_cast<double>(moving.size());
    best.samples = static_cast<int>(moving.size());
  }
  return best;
}

bool correct_velocity(const Wsaqf& clf, const ClfCorrection& c, const Eigen::Ref<const VectorXd>& x,
                      Eigen::Ref<VectorXd> u) noexcept {
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;
  Vec g(x.size());
  const double V = clf.value_gradient(x, g);
  const double g2 = g.squaredNorm();
  if (!(g2 > 0)) return false;  // at the goal
  const double rho = c.gamma * V + c.v0 * std::sqrt(g2) * (1 - std::exp(-x.squaredNorm() / (c.r * c.r)));
  const double slope = g.dot(u);
  if (slope <= -rho) return false;          // already descends V fast enough
  u.noalias() -= ((slope + rho) / g2) * g;  // now grad V . u = -rho exactly
  return true;
}

bool correct_velocity_with_derivative(const Wsaqf& clf, const ClfCorrection& c, const Eigen::Ref<const VectorXd>& x,
                                      const Eigen::Ref<const VectorXd>& w, Eigen::Ref<VectorXd> u,
                                      Eigen::Ref<VectorXd> du) noexcept {
  // Analytic rather than a central difference of the correction: exact, no step to choose, and only O(d^2 L)
  // on top of correct_velocity. Every line differentiates the line of correct_velocity it mirrors (d: along w).
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStateDim, 1>;
  Vec g(x.size()), Hw(x.size());
  const double V = clf.value_gradient_hessian(x, w, g, Hw);
  const double g2 = g.squaredNorm();
  if (!(g2 > 0)) return false;
  const double gn = std::sqrt(g2), dgn = g.dot(Hw) / gn;
  const double E = std::exp(-x.squaredNorm() / (c.r * c.r)), dE = E * (-2 * x.dot(w) / (c.r * c.r));
  const double rho = c.gamma * V + c.v0 * gn * (1 - E);
  const double drho = c.gamma * g.dot(w) + c.v0 * (dgn * (1 - E) - gn * dE);
  const double slope = g.dot(u), dslope = Hw.dot(u) + g.dot(du);
  if (slope <= -rho) return false;
  const double lambda = (slope + rho) / g2;
  const double dlambda = (dslope + drho) / g2 - lambda * (2 * g.dot(Hw)) / g2;
  u.noalias() -= lambda * g;
  du.noalias() -= dlambda * g + lambda * Hw;
  return true;
}

}  // namespace lspbd
