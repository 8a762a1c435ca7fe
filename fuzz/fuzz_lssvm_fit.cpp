// lssvm fit on tiny inputs decoded from the bytes: sizes, sigma, C and the data. Either a clear error or a
// model whose predictions are finite.
#include <cmath>
#include <cstring>

#include "lspbd/core/error.hpp"
#include "lspbd/learn/lssvm.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const int n = 1 + data[0] % 12, d = 1 + data[1] % 4, m = 1 + data[2] % 3;
  size_t pos = 3;
  auto next = [&]() {
    double v = 0;
    if (pos + sizeof v <= size) {
      std::memcpy(&v, data + pos, sizeof v);
      pos += sizeof v;
    }
    return v;
  };
  const double sigma = next(), C = next();
  Eigen::MatrixXd X(n, d), Y(n, m);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = next();
  for (Eigen::Index i = 0; i < Y.size(); ++i) Y.data()[i] = next();
  try {
    const lspbd::Lssvm model = lspbd::Lssvm::fit(X, Y, {sigma, C});
    if (!model.predict(X).allFinite()) __builtin_trap();
  } catch (const lspbd::Error&) {
  }
  return 0;
}
