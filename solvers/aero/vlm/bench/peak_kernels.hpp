// Machine-peak micro kernels for vlm_bench, in their own x86-64-v3 translation unit. No Eigen
// here on purpose: Eigen's alignment (and so struct layouts) changes with -mavx, so Eigen types
// must never cross between TUs built with different -march.
#pragma once

namespace swashplate::vlm::bench {

// Double FMA peak (GFLOP/s) over `threads` threads, register-resident, an FMA = 2 flops per lane.
double fmaPeakGflops(int threads);
// Throughput (operations per second, lanes counted) of 4-wide sqrt, or divide, on one thread.
double sqrtDivThroughput(bool divide);

}  // namespace swashplate::vlm::bench
