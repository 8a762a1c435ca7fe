#pragma once
// A vectorised exp for the Gaussian kernel's arguments (x <= 0), four doubles per AVX2 register.
// Why not Eigen's: its double exp is a rational approximation with a division, about twice the cost of
// this polynomial on AVX2 machines (bench: BM_ExpThroughput; SLEEF and libmvec: docs/design.md). Accuracy: Cody-Waite
// reduction x = n ln2 + r, |r| <= ln2/2, and a degree-11 polynomial of e^r (mpmath's Chebyshev fit, near minimax:
// 1.7e-17 relative with its coefficients rounded to doubles; scripts/exp-coefficients), evaluated by
// Estrin's scheme (short dependency chains, so the loop's iterations overlap); within 2 ulp of
// std::exp over [-745, 0] (tested), exactly 0 below -745.2 as std::exp, NaN for NaN.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define LSPBD_VEXP_AVX2 1
#else
#define LSPBD_VEXP_AVX2 0
#endif

namespace lspbd::detail {

#if LSPBD_VEXP_AVX2

// Always inlined into the kernel rows: in a large unit (the unity files of the pip build) GCC's inlining budget
// ran out and exp4 became a call, +55% instructions per query (bench/callgrind-guard).
#define LSPBD_VEXP_INLINE inline __attribute__((always_inline))

LSPBD_VEXP_INLINE __m256d exp_poly(__m256d r) noexcept {
  // e^r ~ c0 + c1 r + ... + c11 r^11, evaluated by pairs (Estrin): ((c0 + c1 r) + (c2 + c3 r) r^2) + ...
  const __m256d r2 = _mm256_mul_pd(r, r), r4 = _mm256_mul_pd(r2, r2), r8 = _mm256_mul_pd(r4, r4);
  auto pair = [r](double a, double b) { return _mm256_fmadd_pd(_mm256_set1_pd(b), r, _mm256_set1_pd(a)); };
  const __m256d q0 = pair(1.0, 1.0), q1 = pair(0.5000000000000019, 0.1666666666666668),
                q2 = pair(0.0416666666664881, 0.008333333333319601),
                q3 = pair(0.0013888888952314775, 0.00019841269890047113),
                q4 = pair(2.4801485482328494e-05, 2.755724091857897e-06),
                q5 = pair(2.763263963904103e-07, 2.5110037605963777e-08);
  const __m256d s0 = _mm256_fmadd_pd(q1, r2, q0), s1 = _mm256_fmadd_pd(q3, r2, q2), s2 = _mm256_fmadd_pd(q5, r2, q4);
  return _mm256_fmadd_pd(s2, r8, _mm256_fmadd_pd(s1, r4, s0));
}

// 2^n for integer-valued doubles n in [-1022, 1023], by building the exponent bits.
LSPBD_VEXP_INLINE __m256d exp2_int(__m256d n) noexcept {
  const __m256d magic = _mm256_set1_pd(0x1.8p52);  // n + magic holds n in the low mantissa bits
  const __m256i bits = _mm256_sub_epi64(_mm256_castpd_si256(_mm256_add_pd(n, magic)), _mm256_castpd_si256(magic));
  return _mm256_castsi256_pd(_mm256_slli_epi64(_mm256_add_epi64(bits, _mm256_set1_epi64x(1023)), 52));
}

//! e^x for four x <= 709 (the kernel's arguments are <= 0).
LSPBD_VEXP_INLINE __m256d exp4(__m256d x) noexcept {
  const __m256d magic = _mm256_set1_pd(0x1.8p52);
  const __m256d t = _mm256_fmadd_pd(x, _mm256_set1_pd(1.4426950408889634), magic);  // round(x / ln2) + magic
  const __m256d n = _mm256_sub_pd(t, magic);
  __m256d r = _mm256_fnmadd_pd(n, _mm256_set1_pd(0x1.62e42fefa39efp-1), x);  // x - n ln2, ln2 in two parts
  r = _mm256_fnmadd_pd(n, _mm256_set1_pd(0x1.abc9e3b39803fp-56), r);
  const __m256d p = exp_poly(r);
  // p in [0.7, 1.42]: adding n to its exponent field is p 2^n while the result stays normal (x >= -708).
  // t's low 12 mantissa bits are n's two's complement (magic's are zero), so shifting t by 52 gives n << 52.
  const __m256i n_shifted = _mm256_slli_epi64(_mm256_castpd_si256(t), 52);
  __m256d y = _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(p), n_shifted));
  const __m256d low = _mm256_cmp_pd(x, _mm256_set1_pd(-708.0), _CMP_LT_OQ);
  if (!_mm256_testz_pd(low, low)) [[unlikely]] {
    // Subnormal results: p 2^h 2^(n-h), two normal scalings, the last one rounding once as std::exp does.
    const __m256d h = _mm256_round_pd(_mm256_mul_pd(n, _mm256_set1_pd(0.5)), _MM_FROUND_TO_NEG_INF);
    const __m256d tiny = _mm256_mul_pd(_mm256_mul_pd(p, exp2_int(h)), exp2_int(_mm256_sub_pd(n, h)));
    y = _mm256_blendv_pd(y, tiny, low);
    const __m256d zero = _mm256_cmp_pd(x, _mm256_set1_pd(-745.2), _CMP_LT_OQ);  // below the smallest subnormal
    y = _mm256_andnot_pd(zero, y);
  }
  return y;
}

#endif

//! v(i) = exp(v(i)) for every entry, in place; arguments <= 709.
inline void exp_in_place(double* v, Eigen::Index n) noexcept {
  Eigen::Index i = 0;
#if LSPBD_VEXP_AVX2
  for (; i + 4 <= n; i += 4) _mm256_storeu_pd(v + i, exp4(_mm256_loadu_pd(v + i)));
#endif
  for (; i < n; ++i) v[i] = std::exp(v[i]);
}

}  // namespace lspbd::detail
