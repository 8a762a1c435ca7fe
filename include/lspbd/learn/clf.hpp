#pragma once
// A control Lyapunov function learned from demonstrations (after Khansari-Zadeh & Billard, "Learning
// control Lyapunov function to ensure stability of dynamical system-based robot reaching motions", 2014):
// the weighted sum of asymmetric quadratic functions (WSAQF)
//   V(x) = x^T P0 x + sum_l beta_l(x) (x^T P_l (x - mu_l))^2,  beta_l = 1 where x^T P_l (x - mu_l) > 0,
// in the goal frame. V(0) = 0, V > 0 elsewhere (P0 positive definite), V is C1 and radially unbounded,
// so a motion along which V decreases at a positive rate reaches the goal from anywhere.
#include <Eigen/Core>
#include <vector>

namespace lspbd {

//! A direction whose singular value is below this share of the largest, over the demonstrations' positions
//! in the goal frame, is one they do not span: the CLF fit (and the stable DS's attractor) say nothing there.
inline constexpr double kUnspannedShare = 0.05;

//! The largest number of asymmetric terms.
inline constexpr int kMaxClfTerms = 8;

class Wsaqf {
 public:
  Wsaqf() = default;
  //! P0 (d x d, symmetric positive definite), P_l (symmetric positive semidefinite), mu_l, and the length
  //! unit `scale` the matrices are expressed in (x is divided by it). Throws InvalidArgument.
  Wsaqf(Eigen::MatrixXd P0, std::vector<Eigen::MatrixXd> P, std::vector<Eigen::VectorXd> mu, double scale);

  [[nodiscard]] Eigen::Index dim() const noexcept { return P0_.rows(); }
  [[nodiscard]] int terms() const noexcept { return static_cast<int>(P_.size()); }
  [[nodiscard]] const Eigen::MatrixXd& P0() const noexcept { return P0_; }
  [[nodiscard]] const std::vector<Eigen::MatrixXd>& P() const noexcept { return P_; }
  [[nodiscard]] const std::vector<Eigen::VectorXd>& mu() const noexcept { return mu_; }
  [[nodiscard]] double scale() const noexcept { return scale_; }

  //! V(x) and its gradient at x (goal frame). Allocates nothing, throws nothing.
  double value_gradient(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> grad) const noexcept;
  //! The same, and the Hessian times w into hess_w: grad V's directional derivative along w. V is twice
  //! differentiable except where a term switches on (x^T P_l (x - mu_l) = 0, a set of measure zero); there the
  //! Hessian is the side of the terms active at x (q_l > 0). Allocates nothing, throws nothing.
  double value_gradient_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& w,
                                Eigen::Ref<Eigen::VectorXd> grad, Eigen::Ref<Eigen::VectorXd> hess_w) const noexcept;

 private:
  Eigen::MatrixXd P0_;
  std::vector<Eigen::MatrixXd> P_;
  std::vector<Eigen::VectorXd> mu_;
  double scale_ = 1;
};

//! How the CLF fit minimises its objective.
//! L-BFGS is 10-30x faster on the LASA shapes, with the same grid convergence, but not yet the default: it
//! finds other minima (more terms on some shapes) and the test DTWD of stable-ds1 rose 8% over the 8 shapes
//! here (Snake +31%) with it (docs/design.md).
enum class ClfSolver {
  NelderMead,  //!< derivative-free simplex
  Lbfgs,       //!< quasi-Newton on the analytic gradient (LBFGSpp)
};

//! How the CLF is learned.
struct ClfFitOptions {
  int min_terms = 0;  //!< L is chosen in [min_terms, max_terms]: fewest violated samples, then smallest L
  int max_terms = 3;
  int restarts = 3;            //!< random starts per L (seeded)
  int max_evaluations = 6000;  //!< objective evaluations per start
  double w = 1e-4;             //!< weight of the reward for descent in Khansari-Zadeh's objective
  unsigned seed = 1;
  int max_samples = 600;  //!< the fit uses an evenly spaced subset of at most this many samples
  ClfSolver solver = ClfSolver::NelderMead;
  //! Bounds of an asymmetric term on the positions divided by the data's reach (0: unbounded, the default): its
  //! centre within max_centre reaches of the goal, its steepness lambda_max(P_l) within max_steepness x
  //! lambda_max(P0). Restarts outside them are not candidates. Unbounded fits find terms centred thousands of
  //! reaches away and 1e9 times steeper than P0 (near walls the generator's projection has to slide along);
  //! bounded at 3 and 1e3, the fits of the tests' and the benchmark's recordings converged from fewer starts.
  double max_centre = 0;
  double max_steepness = 0;
  //! The restarts of one L run on up to this many threads (0: every core). Their starts are drawn in order
  //! before any runs and ties go to the first, so the fit does not depend on the count.
  int threads = 0;
};

struct ClfFit {
  Wsaqf clf;
  double violated_share = 0;  //!< share of used samples where the demonstrated velocity increases V
  std::vector<double> tried;  //!< violated share for each L tried (index L - min_terms)
  int samples = 0;            //!< samples used (those away from the goal and moving)
};

//! Learns a WSAQF from positions X_G (goal frame, N x d) and velocities Xdot (N x d) by minimising
//! sum_i (1 + w)/2 sign(psi_i) psi_i^2 + (1 - w)/2 psi_i^2, psi_i = cos angle(grad V(x_i), xdot_i), with
//! L-BFGS or Nelder-Mead (P = L L^T keeps every matrix semidefinite; trace P0 = 1 fixes V's free scale), on the
//! directions the samples span (kUnspannedShare); on the others V is the plain quadratic of P0's mean
//! eigenvalue.
[[nodiscard]] ClfFit fit_clf(const Eigen::Ref<const Eigen::MatrixXd>& X_G,
                             const Eigen::Ref<const Eigen::MatrixXd>& Xdot, const ClfFitOptions& options = {});

//! The run-time correction: wherever u does not decrease V at the rate
//! rho(x) = gamma V(x) + v0 |grad V| (1 - exp(-|x|^2 / r^2)), the smallest change (along grad V) that makes it.
struct ClfCorrection {
  double gamma = 0;  //!< 1/s: V decays at least like exp(-gamma t)
  double v0 = 0;     //!< units/s: the least speed down V away from the goal (the speed floor)
  double r = 1;      //!< units: where the speed floor fades out near the goal
};

//! Corrects u in place at x (goal frame); returns true when it changed u. No allocation, no throw.
bool correct_velocity(const Wsaqf& clf, const ClfCorrection& c, const Eigen::Ref<const Eigen::VectorXd>& x,
                      Eigen::Ref<Eigen::VectorXd> u) noexcept;

//! correct_velocity with the directional derivative along w: on entry du is u's, d/dh u(x + h w) at h = 0, and on
//! exit the corrected u's. Analytic (the chain rule through grad V, V's Hessian and rho), so exact where the
//! correction is smooth; where it switches on or off (grad V . u = -rho, or a term of V switching, sets of measure
//! zero) it is the derivative of the branch that x is on. Returns what correct_velocity returns. No allocation,
//! no throw.
bool correct_velocity_with_derivative(const Wsaqf& clf, const ClfCorrection& c,
                                      const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> u,
                                      Eigen::Ref<Eigen::VectorXd> du) noexcept;

}  // namespace lspbd
