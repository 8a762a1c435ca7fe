#pragma once
// Nelder-Mead simplex minimisation (adaptive coefficients of Gao & Han 2012 for higher dimensions).
// Written here for the CLF fit's derivative-free option (ClfSolver::NelderMead, a few dozen parameters, a
// non-smooth sign term; the default); ClfSolver::Lbfgs uses LBFGSpp (liblbfgspp-dev) on the analytic gradient.
#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <vector>

namespace lspbd::detail {

struct NelderMeadResult {
  Eigen::VectorXd x;
  double value = 0;
  int evaluations = 0;
};

template <class F>
NelderMeadResult nelder_mead(F&& f, const Eigen::VectorXd& x0, double step, int max_evaluations, double tol = 1e-10) {
  const Eigen::Index n = x0.size();
  const double dn = static_cast<double>(n);
  const double alpha = 1, beta = 1 + 2 / dn, gamma = 0.75 - 1 / (2 * dn), delta = 1 - 1 / dn;
  std::vector<Eigen::VectorXd> p(static_cast<size_t>(n + 1), x0);
  std::vector<double> v(static_cast<size_t>(n + 1));
  int evals = 0;
  auto eval = [&](const Eigen::VectorXd& x) {
    ++evals;
    return f(x);
  };
  for (Eigen::Index i = 0; i < n; ++i) p[static_cast<size_t>(i + 1)](i) += step;
  for (size_t i = 0; i < p.size(); ++i) v[i] = eval(p[i]);
  std::vector<size_t> order(p.size());
  while (evals < max_evaluations) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    const size_t best = order.front(), worst = order.back(), second = order[order.size() - 2];
    if (v[worst] - v[best] <= tol * (1 + std::abs(v[best]))) break;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
    for (size_t i = 0; i < p.size(); ++i)
      if (i != worst) c += p[i];
    c /= dn;
    const Eigen::VectorXd xr = c + alpha * (c - p[worst]);
    const double vr = eval(xr);
    if (vr < v[best]) {
      const Eigen::VectorXd xe = c + beta * (xr - c);
      const double ve = eval(xe);
      if (ve < vr)
        p[worst] = xe, v[worst] = ve;
      else
        p[worst] = xr, v[worst] = vr;
    } else if (vr < v[second]) {
      p[worst] = xr, v[worst] = vr;
    } else {
      const bool outside = vr < v[worst];
      const Eigen::VectorXd xc =
          outside ? Eigen::VectorXd(c + gamma * (xr - c)) : Eigen::VectorXd(c - gamma * (c - p[worst]));
      const double vc = eval(xc);
      if (vc < (outside ? vr : v[worst])) {
        p[worst] = xc, v[worst] = vc;
      } else {  // shrink towards the best
        for (size_t i = 0; i < p.size(); ++i)
          if (i != best) {
            p[i] = p[best] + delta * (p[i] - p[best]);
            v[i] = eval(p[i]);
          }
      }
    }
  }
  const size_t b = static_cast<size_t>(std::min_element(v.begin(), v.end()) - v.begin());
  return {p[b], v[b], evals};
}

}  // namespace lspbd::detail
