#pragma once
// The CLF fit's parametrisation and objective (Khansari-Zadeh & Billard 2014), with its analytic gradient
// for the quasi-Newton solve (fit_clf). theta packs, for k dimensions and L terms: the lower triangle of L0,
// then per term the lower triangle of L_l and mu_l. P0 = (L0 L0^T / |L0|_F^2 + floor I) / (1 + floor k),
// P_l = L_l L_l^T.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace lspbd::detail {

//! P0's eigenvalues stay >= floor / (1 + floor k) of its trace (1): condition number <= (1 + floor) / floor.
inline constexpr double kClfP0Floor = 0.05;

struct ClfLayout {
  Eigen::Index d;
  int terms;
  [[nodiscard]] Eigen::Index tri() const { return d * (d + 1) / 2; }
  [[nodiscard]] Eigen::Index size() const { return tri() * (1 + terms) + d * terms; }
};

inline Eigen::MatrixXd clf_lower_from(const double* t, Eigen::Index d) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(d, d);
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < d; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) L(i, j) = t[k++];
  return L;
}

inline void clf_add_lower(const Eigen::MatrixXd& G, double* t) {
  Eigen::Index k = 0;
  for (Eigen::Index i = 0; i < G.rows(); ++i)
    for (Eigen::Index j = 0; j <= i; ++j) t[k++] += G(i, j);
}

//! The matrices of theta.
struct ClfParams {
  Eigen::MatrixXd L0, P0;
  std::vector<Eigen::MatrixXd> L, P;
  std::vector<Eigen::VectorXd> mu;
  double t = 0;  //!< |L0|_F^2
};

inline ClfParams clf_params(const Eigen::VectorXd& th, const ClfLayout& lay) {
  const Eigen::Index d = lay.d;
  ClfParams p;
  p.L0 = clf_lower_from(th.data(), d);
  p.t = p.L0.squaredNorm();
  const Eigen::MatrixXd S = p.t > 0 ? Eigen::MatrixXd(p.L0 * p.L0.transpose() / p.t) : Eigen::MatrixXd::Zero(d, d);
  p.P0 = (S + kClfP0Floor * Eigen::MatrixXd::Identity(d, d)) / (1 + kClfP0Floor * static_cast<double>(d));
  Eigen::Index off = lay.tri();
  for (int l = 0; l < lay.terms; ++l) {
    p.L.push_back(clf_lower_from(th.data() + off, d));
    p.P.push_back(p.L.back() * p.L.back().transpose());
    off += lay.tri();
    p.mu.push_back(th.segment(off, d));
    off += d;
  }
  return p;
}

//! The sum over the samples of the objective's terms and of its gradient in P0, P_l, mu_l (when G0 is
//! given), with vectors and matrices of type Vec and Mat: stack types of a small maximum size for the usual
//! 2 or 3 dimensions (Eigen then multiplies coefficient by coefficient, with no call and no allocation),
//! dynamic ones beyond.
template <class Vec, class Mat>
double clf_sample_sums(const ClfParams& p, const Eigen::MatrixXd& X, const Eigen::MatrixXd& U, double w, Mat* G0,
                       std::vector<Mat>* GP, std::vector<Vec>* Gmu) {
  const Eigen::Index d = X.cols(), n = X.rows();
  const size_t terms = p.P.size();
  const Mat P0 = p.P0;
  std::vector<Mat> P(terms);
  std::vector<Vec> mu(terms), h(terms, Vec(d));
  for (size_t l = 0; l < terms; ++l) P[l] = p.P[l], mu[l] = p.mu[l];
  std::vector<double> q(terms);
  Vec g(d), x(d), u(d), a(d), b(d), r(d);
  double J = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    x = X.row(i).transpose();
    u = U.row(i).transpose();
    g.noalias() = 2 * P0 * x;
    for (size_t l = 0; l < terms; ++l) {
      a = 2 * x - mu[l];
      h[l].noalias() = P[l] * a;  // grad of q_l = x^T P_l (x - mu_l)
      a = x - mu[l];
      b.noalias() = P[l] * a;
      q[l] = x.dot(b);
      if (q[l] > 0) g += 2 * q[l] * h[l];
    }
    const double gn = g.norm();
    if (!(gn > 0)) continue;
    const double psi = g.dot(u) / gn;
    J += psi > 0 ? psi * psi : -w * psi * psi;
    if (!G0) continue;
    const double dphi = psi > 0 ? 2 * psi : -2 * w * psi;
    r = (dphi / gn) * (u - psi * g / gn);  // dJ_i / d grad V
    G0->noalias() += 2 * r * x.transpose();
    for (size_t l = 0; l < terms; ++l) {
      if (!(q[l] > 0)) continue;
      const double rh = r.dot(h[l]);
      a = x - mu[l];
      b = 2 * x - mu[l];
      (*GP)[l].noalias() += 2 * rh * x * a.transpose();
      (*GP)[l].noalias() += 2 * q[l] * r * b.transpose();
      a.noalias() = P[l] * x;
      b.noalias() = P[l] * r;
      (*Gmu)[l] -= 2 * rh * a + 2 * q[l] * b;
    }
  }
  return J;
}

//! Khansari-Zadeh's objective, mean over the samples of (1 + w)/2 sign(psi) psi^2 + (1 - w)/2 psi^2 (psi^2
//! where V increases, -w psi^2 where it decreases), psi = cos angle(grad V(x_i), u_i); X: positions (scale 1),
//! U: unit velocities. With grad, also its gradient in theta (V is C1 and so is the objective, except where a
//! term switches on, where its gradient jumps).
inline double clf_objective(const Eigen::VectorXd& th, const ClfLayout& lay, const Eigen::MatrixXd& X,
                            const Eigen::MatrixXd& U, double w, Eigen::VectorXd* grad) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const Eigen::Index d = lay.d, n = X.rows();
  const ClfParams p = clf_params(th, lay);
  MatrixXd G0 = MatrixXd::Zero(d, d);  // dJ/dP0
  std::vector<MatrixXd> GP(p.P.size(), MatrixXd::Zero(d, d));
  std::vector<VectorXd> Gmu(p.P.size(), VectorXd::Zero(d));
  constexpr int kSmall = 4;
  // Stack capacity 8 for at most 4 dimensions: with capacity 4, GCC 12 warns (-Warray-bounds) of the second
  // AVX packet of Eigen's reductions, code that never runs for 4 entries.
  constexpr int kCapacity = 8;
  double J = 0;
  if (d <= kSmall) {
    using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kCapacity, 1>;
    using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kCapacity, kCapacity>;
    Mat g0 = Mat::Zero(d, d);
    std::vector<Mat> gp(p.P.size(), Mat::Zero(d, d));
    std::vector<Vec> gmu(p.P.size(), Vec::Zero(d));
    J = clf_sample_sums<Vec, Mat>(p, X, U, w, grad ? &g0 : nullptr, &gp, &gmu);
    G0 = g0;
    for (size_t l = 0; l < p.P.size(); ++l) GP[l] = gp[l], Gmu[l] = gmu[l];
  } else {
    J = clf_sample_sums<VectorXd, MatrixXd>(p, X, U, w, grad ? &G0 : nullptr, &GP, &Gmu);
  }
  const double inv = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  if (grad) {
    grad->setZero(lay.size());
    // P0 = (L0 L0^T / t + floor I) / c, t = |L0|_F^2.
    if (p.t > 0) {
      const double c = 1 + kClfP0Floor * static_cast<double>(d);
      const MatrixXd Gs = (G0 + G0.transpose()) * inv / c;  // symmetric part, both triangles of dP0
      const MatrixXd LLt = p.L0 * p.L0.transpose();
      const MatrixXd GL0 = Gs * p.L0 / p.t - (Gs.cwiseProduct(LLt).sum() / (p.t * p.t)) * p.L0;
      clf_add_lower(GL0, grad->data());
    }
    Eigen::Index off = lay.tri();
    for (size_t l = 0; l < p.P.size(); ++l) {
      clf_add_lower((GP[l] + GP[l].transpose()) * p.L[l] * inv, grad->data() + off);
      off += lay.tri();
      grad->segment(off, d) += Gmu[l] * inv;
      off += d;
    }
  }
  return J * inv;
}

//! Scratch of clf_value, kept by the caller across evaluations (no allocation after the first).
struct ClfValueWork {
  Eigen::ArrayXXd G, PX;  // n x k: grad V at each sample; P_l x
  Eigen::ArrayXd q, dot, g2;
};

//! The objective's value alone (what Nelder-Mead asks for), as clf_objective(..., nullptr) computes it to
//! round-off, evaluated across the samples at once: each operation runs down a column of n samples, which
//! vectorises, where the per-sample loop above runs k x k products of k = 2 or 3. psi^2 = (g.u)^2 / |g|^2,
//! so neither a square root nor a norm per sample.
inline double clf_value(const Eigen::VectorXd& th, const ClfLayout& lay, const Eigen::MatrixXd& X,
                        const Eigen::MatrixXd& U, double w, ClfValueWork& ws) {
  const Eigen::Index k = lay.d, n = X.rows();
  const ClfParams p = clf_params(th, lay);
  ws.G.resize(n, k);
  ws.PX.resize(n, k);
  const auto Xa = X.array();
  for (Eigen::Index j = 0; j < k; ++j) {  // G = 2 X P0 (P0 symmetric)
    ws.G.col(j) = Xa.col(0) * (2 * p.P0(0, j));
    for (Eigen::Index i = 1; i < k; ++i) ws.G.col(j) += Xa.col(i) * (2 * p.P0(i, j));
  }
  for (size_t l = 0; l < p.P.size(); ++l) {
    const Eigen::MatrixXd& P = p.P[l];
    const Eigen::VectorXd pm = P * p.mu[l];
    for (Eigen::Index j = 0; j < k; ++j) {  // PX = X P_l
      ws.PX.col(j) = Xa.col(0) * P(0, j);
      for (Eigen::Index i = 1; i < k; ++i) ws.PX.col(j) += Xa.col(i) * P(i, j);
    }
    ws.q = Xa.col(0) * (ws.PX.col(0) - pm(0));  // q_l = x^T P_l (x - mu_l)
    for (Eigen::Index j = 1; j < k; ++j) ws.q += Xa.col(j) * (ws.PX.col(j) - pm(j));
    ws.q = 2 * ws.q.max(0.0);  // the term counts where q_l > 0: grad q_l^2 = 2 q_l P_l (2 x - mu_l)
    for (Eigen::Index j = 0; j < k; ++j) ws.G.col(j) += ws.q * (2 * ws.PX.col(j) - pm(j));
  }
  ws.dot = ws.G.col(0) * U.array().col(0);
  ws.g2 = ws.G.col(0).square();
  for (Eigen::Index j = 1; j < k; ++j) {
    ws.dot += ws.G.col(j) * U.array().col(j);
    ws.g2 += ws.G.col(j).square();
  }
  // psi > 0 where V increases along u (weight 1), < 0 where it decreases (-w); no term where grad V = 0.
  ws.q = (ws.g2 > 0).select(ws.dot.square() / ws.g2, 0.0);  // psi^2
  const double J = (ws.dot > 0).select(ws.q, -w * ws.q).sum();
  return n > 0 ? J / static_cast<double>(n) : 0.0;
}

}  // namespace lspbd::detail
