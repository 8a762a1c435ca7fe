// Fits y = x^2 on a few points through the installed lspbd and checks an interpolated value.
#include <cmath>
#include <cstdio>
#include <lspbd/learn/lssvm.hpp>

int main() {
  Eigen::MatrixXd X = Eigen::VectorXd::LinSpaced(21, -1.0, 1.0);
  Eigen::MatrixXd Y = X.array().square().matrix();
  const auto model = lspbd::Lssvm::fit(X, Y, {0.5, 1e4});
  Eigen::VectorXd x(1), y(1);
  x << 0.55;
  model.predict(x, y);
  std::printf("f(0.55) = %.6f (x^2 = %.6f)\n", y(0), 0.55 * 0.55);
  return std::abs(y(0) - 0.55 * 0.55) < 1e-2 ? 0 : 1;
}
