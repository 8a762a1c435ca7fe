// MotionModel::evaluate_with_derivative against independent expectations: the value equals evaluate();
// the derivative equals a Richardson-extrapolated central difference of evaluate() for every registry kind
// (analytic for the LS-SVM kinds and the stabilised DS, the default difference for GMR); stable-ds2's output
// equals what it computed before (three evaluations of f, J_f xdot by a central difference over fd_step),
// to that difference's round-off; its generator step allocates nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "lspbd/motion/registry.hpp"
#include "lspbd/motion/stable_ds.hpp"
#include "lspbd/motion/stable_ds2.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "support/alloc_counter.hpp"
#include "support/case_count.hpp"
#include "support/matrix_compare.hpp"

using namespace lspbd;
using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using lspbd::test::near;

namespace {

// Four demos spiralling into (5, -3) (extent about 100) at four rates (how fast |x - goal| decays, 0.6 to
// 3 per second: the CLF correction then acts on some of them and not on others), 50 Hz for 3 s.
Demonstrations spiral_demos() {
  Demonstrations d;
  d.names = {"x", "y"};
  for (int k = 0; k < 4; ++k) {
    const double a = 0.3 + k * 1.3;
    Demonstration demo;
    demo.id = k;
    demo.t = VectorXd::LinSpaced(151, 0.0, 3.0);
    demo.x.resize(151, 2);
    for (int i = 0; i < 151; ++i) {
      const double t = demo.t(i), r = 100 * std::exp(-(0.6 + 0.8 * k) * t), phi = a + 0.8 * t;
      demo.x.row(i) << 5 + r * std::cos(phi), -3 + r * std::sin(phi);
    }
    d.demos.push_back(demo);
  }
  return d;
}

// sigma and C fixed; for stable-ds1/2 a CLF decay rate 40 times the kind's default, so that the correction
// acts at about half of the random points (and its derivative is tested, not only the LS-SVM's).
LearnSettings fixed_settings() {
  LearnSettings s;
  s.sigma = 30.0;
  s.C = 100.0;
  s.convergence_rate_factor = 4.0;
  return s;
}

const Demonstrations& demos() {
  static const Demonstrations d = spiral_demos();
  return d;
}

// Each kind learnt once for the tests of this file (the CLF fit takes seconds).
const MotionModel& learned(const std::string& kind) {
  static std::map<std::string, std::unique_ptr<MotionModel>> cache;
  auto& m = cache[kind];
  if (!m) m = learn_model(kind, demos(), kind == "gmr" ? LearnSettings{} : fixed_settings());
  return *m;
}

// A random state near the demonstrations: a demonstration sample moved by up to 20 along each axis, with a
// velocity of up to 100 a second along each.
VectorXd random_state(std::mt19937& rng, const MotionModel& m) {
  std::uniform_int_distribution<int> pick_demo(0, static_cast<int>(demos().demos.size()) - 1);
  const Demonstration& d = demos().demos[static_cast<size_t>(pick_demo(rng))];
  std::uniform_int_distribution<Index> pick_sample(0, d.samples() - 1);
  std::uniform_real_distribution<double> p(-20, 20), v(-100, 100);
  VectorXd s(m.state_dim());
  s.head(m.dim()) = d.x.row(pick_sample(rng)).transpose();
  for (Index i = 0; i < m.dim(); ++i) s(i) += p(rng);
  for (Index i = m.dim(); i < s.size(); ++i) s(i) = v(rng);
  return s;
}

// Which branch f of stable-ds1 is on at x_G (goal frame): whether the CLF corrects, and which of V's terms
// are on (q_l > 0, computed here from the CLF's parameters), as bits. f is smooth while this stays the same.
int branch(const StableDsModel& f, const VectorXd& x_G) {
  VectorXd u(x_G.size());
  f.uncorrected(x_G, u);
  const Wsaqf& V = *f.clf();
  int pattern = correct_velocity(V, f.correction(), x_G, u) ? 1 : 0;
  const VectorXd xn = x_G / V.scale();
  for (int l = 0; l < V.terms(); ++l) {
    const MatrixXd& P = V.P()[static_cast<size_t>(l)];
    pattern = 2 * pattern + (xn.dot(P * (xn - V.mu()[static_cast<size_t>(l)])) > 0);
  }
  return pattern;
}

bool corrects(const StableDsModel& f, int pattern) { return pattern >= (1 << f.clf()->terms()); }

}  // namespace

TEST(EvaluateWithDerivative, IsTheValueAndTheDirectionalDerivativeForEveryKind) {
  // D(h) = (f(s + h d) - f(s - h d)) / 2h with h |d| = fd_step = 1e-5 of the extent (also the step of the kinds
  // that difference: gmr, and stable-ds2 itself); R = (4 D(h) - D(2h)) / 3 has an O(h^4) error against D(h)'s
  // O(h^2), and |D(h) - D(2h)| estimates three times D(h)'s: the tolerance is ten times that estimate plus the
  // round-off eps |f| / h. Left out: points where the CLF correction, or one of V's terms while it corrects,
  // switches within 2h (f is not differentiable there; a random point is that close with probability about
  // 1e-4). The median tolerance is checked to be small, so that the comparison has teeth.
  const double eps = std::numeric_limits<double>::epsilon();
  const int per_kind = test::case_count(200);
  for (const char* kind : {"position", "ds1", "ds2", "prior-ds1", "stable-ds1", "stable-ds2", "gmr"}) {
    SCOPED_TRACE(kind);
    const MotionModel* model = &learned(kind);
    const StableDsModel* stable = dynamic_cast<const StableDsModel*>(model);
    if (const auto* ds2 = dynamic_cast<const StableDs2Model*>(model))
      stable = dynamic_cast<const StableDsModel*>(&ds2->velocity_model());
    std::mt19937 rng(51);
    const Index d = model->dim(), m = model->output_dim();
    const double fd_step = 1e-5 * model->demos().extent;
    int compared = 0, corrected = 0;
    std::vector<double> relative;
    for (int t = 0; t < per_kind; ++t) {
      const VectorXd state = random_state(rng, *model), dir = random_state(rng, *model) - random_state(rng, *model);
      VectorXd goal = model->goal();
      if (t % 2) goal += VectorXd::Constant(d, 7.0);  // a moved goal
      VectorXd out(m), dout(m), ref(m);
      model->evaluate_with_derivative(state, goal, dir, fd_step, out, dout);
      model->evaluate(state, goal, ref);
      EXPECT_TRUE(near(out, ref, 1e-12, 1e-12)) << "value at case " << t;
      const double h = fd_step / dir.norm();
      if (stable && stable->clf()) {  // the branch over the five points
        const int at = branch(*stable, state.head(d) - goal);
        bool same = true;
        for (double a : {-2 * h, -h, h, 2 * h}) same = same && branch(*stable, (state + a * dir).head(d) - goal) == at;
        if (!same) continue;
        corrected += corrects(*stable, at);
      }
      ++compared;
      auto f = [&](double a) {
        VectorXd r(m);
        model->evaluate(VectorXd(state + a * dir), goal, r);
        return r;
      };
      const VectorXd Dh = (f(h) - f(-h)) / (2 * h), D2h = (f(2 * h) - f(-2 * h)) / (4 * h);
      const VectorXd R = (4 * Dh - D2h) / 3;
      // f's own round-off, measured: second differences at steps of 1e-3 h, where the curvature adds 1e-6 of
      // a difference at h and what remains is the noise of f's sums (far above eps |f| where they cancel).
      double noise = 0;
      for (double a : {1e-3 * h, 2e-3 * h, 3e-3 * h}) noise = std::max(noise, (f(a) - 2 * ref + f(-a)).cwiseAbs().maxCoeff());
      const double tol =
          10 * ((Dh - D2h).cwiseAbs().maxCoeff() + (eps * (1 + ref.cwiseAbs().maxCoeff()) + noise) / h);
      EXPECT_TRUE(near(dout, R, tol)) << "case " << t;
      relative.push_back(tol / (1e-300 + R.cwiseAbs().maxCoeff()));
    }
    EXPECT_GT(compared, per_kind * 95 / 100);
    if (stable && stable->clf()) {  // both branches
      EXPECT_GT(corrected, compared / 5);
      EXPECT_LT(corrected, compared * 4 / 5);
    }
    std::nth_element(relative.begin(), relative.begin() + static_cast<long>(relative.size() / 2), relative.end());
    EXPECT_LT(relative[relative.size() / 2], 1e-5);
  }
}

TEST(EvaluateWithDerivative, StableDs2AgreesWithItsFormerCentralDifference) {
  // The former stable-ds2: f(x), then J_f(x) v = (f(x + h v) - f(x - h v)) / 2h with h |v| = fd_step. Its
  // round-off dominates (fd_step is 1e-6 of the extent): its error is at most f's round-off times |v| / fd_step.
  // f's round-off, per output: the residual sums N kernel terms in four lanes, at most about (N / 4 + 8) eps
  // times the sum of the terms' magnitudes (|alpha_i| k_i), and the prior and the CLF correction add a few eps
  // times theirs (|A x|, |u|, |f|, rho / |grad V|); F sums all of them and (N / 4 + 8) eps F is used. Its
  // truncation error, fd_step^2 / 6 times f's third derivative, is mostly below 1e-10 of that, but not near the
  // goal, where |grad V| is small and the correction's third derivative large (a case 6 mm from the goal was off
  // by 1.9e-3, 100 times more at 10 fd_step: O(h^2)): it is estimated by Richardson, (D(2h) - D(h)) / 3 from the
  // same f, and added. The round-off bound plus that estimate, times two, is the tolerance. Left out: points
  // where f switches branch within 2 fd_step (the former difference was no derivative there).
  const MotionModel* model = &learned("stable-ds2");
  const auto& ds2 = dynamic_cast<const StableDs2Model&>(*model);
  const auto& f = dynamic_cast<const StableDsModel&>(ds2.velocity_model());
  ASSERT_TRUE(f.clf().has_value());
  const Lssvm& r = f.residual();
  const ClfCorrection& c = f.correction();
  const double eps = std::numeric_limits<double>::epsilon(), g = 1 / (r.params().sigma * r.params().sigma);
  const double lanes = static_cast<double>(r.size()) / 4 + 8;
  const Index n = model->dim();
  std::mt19937 rng(53);
  const int cases = test::case_count(2000);
  double worst = 0;
  int compared = 0, corrected = 0;
  for (int t = 0; t < cases; ++t) {
    const VectorXd s = random_state(rng, *model);
    const VectorXd x = s.head(n), v = s.tail(n), x_G = x - f.goal();
    const double speed = v.norm(), h = ds2.fd_step() / speed;
    const int at = branch(f, x_G);
    if (branch(f, x_G + h * v) != at || branch(f, x_G - h * v) != at || branch(f, x_G + 2 * h * v) != at ||
        branch(f, x_G - 2 * h * v) != at)
      continue;
    ++compared;
    corrected += corrects(f, at);
    VectorXd out(2 * n), fx(n), fp(n), fm(n), former(2 * n);
    model->evaluate(s, out);
    f.evaluate(x, fx);
    f.evaluate(VectorXd(x + h * v), fp);
    f.evaluate(VectorXd(x - h * v), fm);
    former << v, -ds2.gain() * (v - fx) + (fp - fm) / (2 * h);
    VectorXd fp2(n), fm2(n);
    f.evaluate(VectorXd(x + 2 * h * v), fp2);
    f.evaluate(VectorXd(x - 2 * h * v), fm2);
    const VectorXd truncation = ((fp2 - fm2) / (4 * h) - (fp - fm) / (2 * h)).cwiseAbs() / 3;
    VectorXd u(n), grad(n);
    f.uncorrected(x_G, u);
    const double V = f.clf()->value_gradient(x_G, grad);
    const double rho = c.gamma * V + c.v0 * grad.norm() * (1 - std::exp(-x_G.squaredNorm() / (c.r * c.r)));
    VectorXd F = (f.attractor() * x_G).cwiseAbs() + u.cwiseAbs() + fx.cwiseAbs();
    F.array() += rho / grad.norm();
    for (Index i = 0; i < r.size(); ++i)
      F +=
          r.alpha().row(i).transpose().cwiseAbs() * std::exp(-g * (r.support().row(i).transpose() - x_G).squaredNorm());
    const VectorXd bound = lanes * eps * F * speed / ds2.fd_step() + truncation;
    EXPECT_TRUE(near(out.head(n), former.head(n), 0));
    for (Index k = 0; k < n; ++k) {
      EXPECT_NEAR(out(n + k), former(n + k), 2 * bound(k)) << "case " << t << ", output " << k;
      worst = std::max(worst, std::abs(out(n + k) - former(n + k)) / bound(k));
    }
  }
  EXPECT_GT(compared, cases * 99 / 100);
  EXPECT_GT(corrected, compared / 5);
  EXPECT_LT(corrected, compared * 4 / 5);
  RecordProperty("worst_error_over_bound", std::to_string(worst));
}

TEST(EvaluateWithDerivative, StableDs2StepAndQueryAllocateNothing) {
  if (!test::alloc_counting_available()) GTEST_SKIP() << "malloc interposer off under sanitizers";
  const MotionModel* model = &learned("stable-ds2");
  ReproductionOptions o;
  o.dt = 0.001;
  o.velocity_field.radius = 1.0;
  MotionGenerator gen(*model, o);
  const VectorXd start = demos().demos[0].x.row(0).transpose();
  gen.reset(start);
  std::mt19937 rng(5);
  VectorXd s = random_state(rng, *model), out(model->output_dim()), dout(model->output_dim()),
           dir = VectorXd::Ones(model->state_dim());
  test::AllocCounter counter;
  int running = 0;
  for (int i = 0; i < 2000; ++i) running += gen.step() == Status::Running;  // reset() is not real-time: not here
  for (int i = 0; i < 100; ++i) {
    model->evaluate(s, out);
    model->evaluate_with_derivative(s, model->goal(), dir, 1e-3, out, dout);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(running, 2000);  // every step was a real one (the demo takes 3 s at 1 kHz)
}
