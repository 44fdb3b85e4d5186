#include "solvers/aero/vlm/bench/peak_kernels.hpp"

#include <immintrin.h>

#include <algorithm>
#include <chrono>

namespace swashplate::vlm::bench {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
volatile double g_sink = 0.0;  // keeps the measured loops alive
}  // namespace

// 12 independent 4-wide FMA chains: enough to cover FMA latency times the number of FMA ports.
double fmaPeakGflops(int threads) {
  const long iters = 40'000'000;
  double best = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto t0 = Clock::now();
#pragma omp parallel num_threads(threads)
    {
      // Named registers, not an array: an array indexed in a loop lives on the stack and the
      // measurement becomes store-forwarding bound instead of FMA bound.
      __m256d a0 = _mm256_set1_pd(1.000), a1 = _mm256_set1_pd(1.001), a2 = _mm256_set1_pd(1.002);
      __m256d a3 = _mm256_set1_pd(1.003), a4 = _mm256_set1_pd(1.004), a5 = _mm256_set1_pd(1.005);
      __m256d a6 = _mm256_set1_pd(1.006), a7 = _mm256_set1_pd(1.007), a8 = _mm256_set1_pd(1.008);
      __m256d a9 = _mm256_set1_pd(1.009), a10 = _mm256_set1_pd(1.010), a11 = _mm256_set1_pd(1.011);
      const __m256d m = _mm256_set1_pd(0.999999999);
      const __m256d c = _mm256_set1_pd(1e-9);
      for (long i = 0; i < iters; ++i) {
        a0 = _mm256_fmadd_pd(a0, m, c);
        a1 = _mm256_fmadd_pd(a1, m, c);
        a2 = _mm256_fmadd_pd(a2, m, c);
        a3 = _mm256_fmadd_pd(a3, m, c);
        a4 = _mm256_fmadd_pd(a4, m, c);
        a5 = _mm256_fmadd_pd(a5, m, c);
        a6 = _mm256_fmadd_pd(a6, m, c);
        a7 = _mm256_fmadd_pd(a7, m, c);
        a8 = _mm256_fmadd_pd(a8, m, c);
        a9 = _mm256_fmadd_pd(a9, m, c);
        a10 = _mm256_fmadd_pd(a10, m, c);
        a11 = _mm256_fmadd_pd(a11, m, c);
      }
      const __m256d s = _mm256_add_pd(
          _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)),
                        _mm256_add_pd(_mm256_add_pd(a4, a5), _mm256_add_pd(a6, a7))),
          _mm256_add_pd(_mm256_add_pd(a8, a9), _mm256_add_pd(a10, a11)));
      double out[4];
      _mm256_storeu_pd(out, s);
#pragma omp critical
      g_sink = g_sink + out[0] + out[3];
    }
    const double t = seconds(t0, Clock::now());
    best = std::max(best, static_cast<double>(iters) * 12.0 * 8.0 * threads / t * 1e-9);
  }
  return best;
}

// Throughput of 4-wide sqrt or divide (independent operations per second, lanes counted).
double sqrtDivThroughput(bool divide) {
  const long iters = 20'000'000;
  __m256d a0 = _mm256_set1_pd(1.5), a1 = _mm256_set1_pd(1.6), a2 = _mm256_set1_pd(1.7), a3 = _mm256_set1_pd(1.8);
  __m256d a4 = _mm256_set1_pd(1.9), a5 = _mm256_set1_pd(2.0), a6 = _mm256_set1_pd(2.1), a7 = _mm256_set1_pd(2.2);
  const __m256d one = _mm256_set1_pd(1.0000001);
  const auto t0 = Clock::now();
  // 8 independent chains (more than latency / throughput); sqrt(x + 1) and x / 1.0000001 stay
  // finite and positive forever. The add of the sqrt chain runs on another pipe.
  if (divide) {
    for (long i = 0; i < iters; ++i) {
      a0 = _mm256_div_pd(a0, one);
      a1 = _mm256_div_pd(a1, one);
      a2 = _mm256_div_pd(a2, one);
      a3 = _mm256_div_pd(a3, one);
      a4 = _mm256_div_pd(a4, one);
      a5 = _mm256_div_pd(a5, one);
      a6 = _mm256_div_pd(a6, one);
      a7 = _mm256_div_pd(a7, one);
    }
  } else {
    for (long i = 0; i < iters; ++i) {
      a0 = _mm256_sqrt_pd(_mm256_add_pd(a0, one));
      a1 = _mm256_sqrt_pd(_mm256_add_pd(a1, one));
      a2 = _mm256_sqrt_pd(_mm256_add_pd(a2, one));
      a3 = _mm256_sqrt_pd(_mm256_add_pd(a3, one));
      a4 = _mm256_sqrt_pd(_mm256_add_pd(a4, one));
      a5 = _mm256_sqrt_pd(_mm256_add_pd(a5, one));
      a6 = _mm256_sqrt_pd(_mm256_add_pd(a6, one));
      a7 = _mm256_sqrt_pd(_mm256_add_pd(a7, one));
    }
  }
  const __m256d acc0 = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)),
                                     _mm256_add_pd(_mm256_add_pd(a4, a5), _mm256_add_pd(a6, a7)));
  const double t = seconds(t0, Clock::now());
  double out[4];
  _mm256_storeu_pd(out, acc0);
  g_sink = g_sink + out[0];
  return static_cast<double>(iters) * 8.0 * 4.0 / t;
}

}  // namespace swashplate::vlm::bench
