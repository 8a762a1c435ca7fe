#pragma once
// The query of eq. 4 without bias: out(c) += sum_j A(j, c) exp(-g |S(j, :) - x|^2), c < m, fused in one
// pass over the samples: distances, the kernel value and the m dot products of four samples stay in
// registers (no kernel row is written out). S (N x d) and A (N x m) are column-major, so four samples
// of one input dimension or one output are one contiguous load. Allocates nothing, throws nothing.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "core/detail/vexp.hpp"

namespace lspbd::detail {

// Fallback and remainder: the plain formula, sample by sample.
inline void kernel_row_dot_plain(const double* S, Eigen::Index n, Eigen::Index first, Eigen::Index d, const double* x,
                                 double g, const double* A, Eigen::Index m, double* out) noexcept {
  for (Eigen::Index j = first; j < n; ++j) {
    double d2 = 0;
    for (Eigen::Index r = 0; r < d; ++r) {
      const double diff = S[r * n + j] - x[r];
      d2 += diff * diff;
    }
    const double k = std::exp(-g * d2);
    for (Eigen::Index c = 0; c < m; ++c) out[c] += A[c * n + j] * k;
  }
}

#if LSPBD_VEXP_AVX2

inline double horizontal_sum(__m256d v) noexcept {
  const __m128d s = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd(v, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}

// D > 0: the input dimension fixed at compile time (the loops unroll and x stays in registers); D = 0: d.
template <int D, int M>
void kernel_row_dot_avx2(const double* S, Eigen::Index n, Eigen::Index d, const double* x, double g, const double* A,
                         double* out) noexcept {
  if constexpr (D > 0) d = D;
  __m256d acc[M];
  for (int c = 0; c < M; ++c) acc[c] = _mm256_setzero_pd();
  const __m256d neg_g = _mm256_set1_pd(-g);
  Eigen::Index j = 0;
  for (; j + 4 <= n; j += 4) {
    // Two partial sums of the squared distance: half the dependency chain.
    __m256d diff = _mm256_sub_pd(_mm256_loadu_pd(S + j), _mm256_set1_pd(x[0]));
    __m256d d2a = _mm256_mul_pd(diff, diff), d2b = _mm256_setzero_pd();
    for (Eigen::Index r = 1; r < d; ++r) {
      diff = _mm256_sub_pd(_mm256_loadu_pd(S + r * n + j), _mm256_set1_pd(x[r]));
      if (r % 2) {
        d2b = _mm256_fmadd_pd(diff, diff, d2b);
      } else {
        d2a = _mm256_fmadd_pd(diff, diff, d2a);
      }
    }
    const __m256d k = exp4(_mm256_mul_pd(neg_g, _mm256_add_pd(d2a, d2b)));
    for (int c = 0; c < M; ++c) acc[c] = _mm256_fmadd_pd(_mm256_loadu_pd(A + c * n + j), k, acc[c]);
  }
  for (int c = 0; c < M; ++c) out[c] += horizontal_sum(acc[c]);
  kernel_row_dot_plain(S, n, j, d, x, g, A, M, out);
}

template <int M>
void kernel_row_dot_avx2_d(const double* S, Eigen::Index n, Eigen::Index d, const double* x, double g, const double* A,
                           double* out) noexcept {
  switch (d) {  // the input dimensions of the paper's formalisms (2-D and 3-D positions, with velocities)
    case 2:
      return kernel_row_dot_avx2<2, M>(S, n, d, x, g, A, out);
    case 3:
      return kernel_row_dot_avx2<3, M>(S, n, d, x, g, A, out);
    case 4:
      return kernel_row_dot_avx2<4, M>(S, n, d, x, g, A, out);
    case 6:
      return kernel_row_dot_avx2<6, M>(S, n, d, x, g, A, out);
    default:
      return kernel_row_dot_avx2<0, M>(S, n, d, x, g, A, out);
  }
}

#endif

//! out(0..m) += sum_j A(j, :) exp(-g |S(j, :) - x|^2); S is n x d and A is n x m, both column-major.
inline void kernel_row_dot(const double* S, Eigen::Index n, Eigen::Index d, const double* x, double g, const double* A,
                           Eigen::Index m, double* out) noexcept {
#if LSPBD_VEXP_AVX2
  switch (m) {  // the accumulators must be registers: one instance per output count up to 8
    case 1:
      return kernel_row_dot_avx2_d<1>(S, n, d, x, g, A, out);
    case 2:
      return kernel_row_dot_avx2_d<2>(S, n, d, x, g, A, out);
    case 3:
      return kernel_row_dot_avx2_d<3>(S, n, d, x, g, A, out);
    case 4:
      return kernel_row_dot_avx2_d<4>(S, n, d, x, g, A, out);
    case 5:
      return kernel_row_dot_avx2_d<5>(S, n, d, x, g, A, out);
    case 6:
      return kernel_row_dot_avx2_d<6>(S, n, d, x, g, A, out);
    case 7:
      return kernel_row_dot_avx2_d<7>(S, n, d, x, g, A, out);
    case 8:
      return kernel_row_dot_avx2_d<8>(S, n, d, x, g, A, out);
    default:
      break;
  }
  // More outputs: eight at a time, each pass recomputing the kernel values (cheaper than spilling).
  Eigen::Index c = 0;
  for (; c + 8 <= m; c += 8) kernel_row_dot_avx2_d<8>(S, n, d, x, g, A + c * n, out + c);
  if (c < m) kernel_row_dot(S, n, d, x, g, A + c * n, m - c, out + c);
#else
  kernel_row_dot_plain(S, n, 0, d, x, g, A, m, out);
#endif
}

}  // namespace lspbd::detail
