#pragma once
// The query of eq. 4 without bias and its directional derivative along v, in the same one pass:
//   out(c)  += sum_j A(j, c) k_j,                      k_j = exp(-g |S(j, :) - x|^2),
//   dout(c) += sum_j A(j, c) k_j (S(j, :) - x) . v,
// so that d/dh f(x + h v) at h = 0 is 2 g dout (d/dh k_j(x + h v) = -2 g k_j (x - S(j, :)) . v). The exp, the
// expensive part, is shared; the derivative adds d + m FMAs per sample. Same layout and loop shape as
// kernel_row.hpp. Allocates nothing, throws nothing.
#include <Eigen/Core>
#include <cmath>

#include "core/detail/kernel_row.hpp"
#include "core/detail/vexp.hpp"

namespace lspbd::detail {

// Fallback and remainder: the plain formula, sample by sample.
inline void kernel_row_dot_directional_plain(const double* S, Eigen::Index n, Eigen::Index first, Eigen::Index d,
                                             const double* x, const double* v, double g, const double* A,
                                             Eigen::Index m, double* out, double* dout) noexcept {
  for (Eigen::Index j = first; j < n; ++j) {
    double d2 = 0, p = 0;
    for (Eigen::Index r = 0; r < d; ++r) {
      const double diff = S[r * n + j] - x[r];
      d2 += diff * diff;
      p += diff * v[r];
    }
    const double k = std::exp(-g * d2), kp = k * p;
    for (Eigen::Index c = 0; c < m; ++c) {
      out[c] += A[c * n + j] * k;
      dout[c] += A[c * n + j] * kp;
    }
  }
}

#if LSPBD_VEXP_AVX2

// D > 0: the input dimension fixed at compile time; D = 0: d. M outputs, 2 M accumulators.
template <int D, int M>
void kernel_row_dot_directional_avx2(const double* S, Eigen::Index n, Eigen::Index d, const double* x, const double* v,
                                     double g, const double* A, double* out, double* dout) noexcept {
  if constexpr (D > 0) d = D;
  __m256d acc[M], dacc[M];
  for (int c = 0; c < M; ++c) acc[c] = dacc[c] = _mm256_setzero_pd();
  const __m256d neg_g = _mm256_set1_pd(-g);
  Eigen::Index j = 0;
  for (; j + 4 <= n; j += 4) {
    __m256d diff = _mm256_sub_pd(_mm256_loadu_pd(S + j), _mm256_set1_pd(x[0]));
    __m256d d2a = _mm256_mul_pd(diff, diff), d2b = _mm256_setzero_pd();
    __m256d p = _mm256_mul_pd(diff, _mm256_set1_pd(v[0]));
    for (Eigen::Index r = 1; r < d; ++r) {
      diff = _mm256_sub_pd(_mm256_loadu_pd(S + r * n + j), _mm256_set1_pd(x[r]));
      if (r % 2) {
        d2b = _mm256_fmadd_pd(diff, diff, d2b);
      } else {
        d2a = _mm256_fmadd_pd(diff, diff, d2a);
      }
      p = _mm256_fmadd_pd(diff, _mm256_set1_pd(v[r]), p);
    }
    const __m256d k = exp4(_mm256_mul_pd(neg_g, _mm256_add_pd(d2a, d2b)));
    const __m256d kp = _mm256_mul_pd(k, p);
    for (int c = 0; c < M; ++c) {
      const __m256d a = _mm256_loadu_pd(A + c * n + j);
      acc[c] = _mm256_fmadd_pd(a, k, acc[c]);
      dacc[c] = _mm256_fmadd_pd(a, kp, dacc[c]);
    }
  }
  for (int c = 0; c < M; ++c) {
    out[c] += horizontal_sum(acc[c]);
    dout[c] += horizontal_sum(dacc[c]);
  }
  kernel_row_dot_directional_plain(S, n, j, d, x, v, g, A, M, out, dout);
}

template <int M>
void kernel_row_dot_directional_avx2_d(const double* S, Eigen::Index n, Eigen::Index d, const double* x,
                                       const double* v, double g, const double* A, double* out, double* dout) noexcept {
  switch (d) {  // as kernel_row_dot: the paper's input dimensions
    case 2:
      return kernel_row_dot_directional_avx2<2, M>(S, n, d, x, v, g, A, out, dout);
    case 3:
      return kernel_row_dot_directional_avx2<3, M>(S, n, d, x, v, g, A, out, dout);
    case 4:
      return kernel_row_dot_directional_avx2<4, M>(S, n, d, x, v, g, A, out, dout);
    case 6:
      return kernel_row_dot_directional_avx2<6, M>(S, n, d, x, v, g, A, out, dout);
    default:
      return kernel_row_dot_directional_avx2<0, M>(S, n, d, x, v, g, A, out, dout);
  }
}

#endif

//! out(0..m) += sum_j A(j, :) k_j and dout(0..m) += sum_j A(j, :) k_j (S(j, :) - x) . v, k_j = exp(-g |S(j, :) - x|^2);
//! S is n x d and A is n x m, both column-major.
inline void kernel_row_dot_directional(const double* S, Eigen::Index n, Eigen::Index d, const double* x,
                                       const double* v, double g, const double* A, Eigen::Index m, double* out,
                                       double* dout) noexcept {
#if LSPBD_VEXP_AVX2
  switch (m) {  // twice the accumulators of kernel_row_dot: up to 4 outputs they all stay in registers
    case 1:
      return kernel_row_dot_directional_avx2_d<1>(S, n, d, x, v, g, A, out, dout);
    case 2:
      return kernel_row_dot_directional_avx2_d<2>(S, n, d, x, v, g, A, out, dout);
    case 3:
      return kernel_row_dot_directional_avx2_d<3>(S, n, d, x, v, g, A, out, dout);
    case 4:
      return kernel_row_dot_directional_avx2_d<4>(S, n, d, x, v, g, A, out, dout);
    case 5:
      return kernel_row_dot_directional_avx2_d<5>(S, n, d, x, v, g, A, out, dout);
    case 6:
      return kernel_row_dot_directional_avx2_d<6>(S, n, d, x, v, g, A, out, dout);
    default:
      break;
  }
  // More outputs: six at a time, each pass recomputing the kernel values.
  Eigen::Index c = 0;
  for (; c + 6 <= m; c += 6) kernel_row_dot_directional_avx2_d<6>(S, n, d, x, v, g, A + c * n, out + c, dout + c);
  if (c < m) kernel_row_dot_directional(S, n, d, x, v, g, A + c * n, m - c, out + c, dout + c);
#else
  kernel_row_dot_directional_plain(S, n, 0, d, x, v, g, A, m, out, dout);
#endif
}

}  // namespace lspbd::detail
