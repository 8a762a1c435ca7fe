// The hot paths at fixed sizes, for the instruction-count guard (bench/callgrind-guard): each case does its
// measured work inside one noinline function named lspbd_guard_<case>, which callgrind counts alone
// (--toggle-collect), so setup (data, training) is not in the figure.
// Usage: lspbd_bench_hotpath query|fit|nystrom|step|cycle
#include <cstring>
#include <iostream>

#include "bench_data.hpp"
#include "lspbd/learn/lssvm.hpp"
#include "lspbd/reproduce/reproduction.hpp"
#include "lspbd/motion/lssvm_model.hpp"

using namespace lspbd;

extern "C" {
// 1000 queries of an N = 2000, 6-D, 6-output model (the real-time query).
__attribute__((noinline)) double lspbd_guard_query(const Lssvm& m, const Eigen::MatrixXd& X, Eigen::VectorXd& out) {
  double sum = 0;
  Eigen::VectorXd x(X.cols());
  for (int i = 0; i < 1000; ++i) {
    x = X.row(i % X.rows()).transpose();
    m.predict(x, out);
    sum += out(0);
  }
  return sum;
}
// One exact fit at N = 500 (below the size at which the fit goes to the threaded LAPACK: one core, Eigen).
__attribute__((noinline)) double lspbd_guard_fit(const bench::Pairs& d) {
  return Lssvm::fit(d.X, d.Y, {300.0, 16.0}).bias()(0);
}
// One fixed-size fit: N = 4000, m = 100 landmarks.
__attribute__((noinline)) double lspbd_guard_nystrom(const bench::Pairs& d) {
  return Lssvm::fit_nystrom(d.X, d.Y, {300.0, 16.0}, {100, 1}).bias()(0);
}
// 1000 steps of the second-order DS at 1 kHz with the velocity field (N ~ 500 pairs of 6-D inputs: every
// 4th sample, so that training stays below the threaded LAPACK fit, slow under valgrind).
__attribute__((noinline)) double lspbd_guard_step(MotionGenerator& gen, const Eigen::VectorXd& start) {
  for (int i = 0; i < 1000; ++i)
    if (gen.step() != Status::Running) gen.reset(start);
  return gen.position()(0);
}
// The same 1000 cycles through the controller's interface, step(input, output): this cycle's measured
// position and goal in, the reference out (the goal is set every cycle, as a tracking controller does).
__attribute__((noinline)) double lspbd_guard_cycle(MotionGenerator& gen, const Eigen::VectorXd& start) {
  GeneratorInput in;
  in.goal = gen.goal();
  in.measured_position = start;
  GeneratorOutput out = gen.make_output();
  for (int i = 0; i < 1000; ++i) {
    in.measured_position = out.position;
    if (gen.step(in, out) != Status::Running) gen.reset(start);
  }
  return out.position(0);
}
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: lspbd_bench_hotpath query|fit|nystrom|step|cycle\n";
    return 2;
  }
  const std::string c = argv[1];
  double r = 0;
  if (c == "query") {
    // Built from parts, not fitted: a fit at N = 2000 takes minutes under valgrind, and the query's
    // instructions do not depend on the coefficients' values.
    const auto d = bench::smooth_curves(2000);
    const Lssvm m = Lssvm::from_parts({300.0, 16.0}, d.X, d.Y, Eigen::VectorXd::Zero(6));
    Eigen::VectorXd out(6);
    r = lspbd_guard_query(m, d.X, out);
  } else if (c == "fit") {
    r = lspbd_guard_fit(bench::smooth_curves(500));
  } else if (c == "nystrom") {
    r = lspbd_guard_nystrom(bench::smooth_curves(4000));
  } else if (c == "step" || c == "cycle") {  // the same generator, through step() or step(input, output)
    const Demonstrations demos = bench::bench_demos();
    const auto model = train(demos, {ModelType::SecondOrderDs, {300.0, 16.0}, std::nullopt, 4});
    ReproductionOptions o;
    o.dt = 0.001;
    o.velocity_field.radius = 10.0;
    MotionGenerator gen(*model, o);
    const Eigen::VectorXd start = demos.demos[0].x.row(0).transpose();
    gen.reset(start);
    r = c == "step" ? lspbd_guard_step(gen, start) : lspbd_guard_cycle(gen, start);
  } else {
    std::cerr << "lspbd_bench_hotpath: unknown case '" << c << "'\n";
    return 2;
  }
  std::cout << r << "\n";
  return 0;
}
