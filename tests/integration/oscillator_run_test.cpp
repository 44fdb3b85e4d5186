// The split oscillator over real processes and DDS: the distributed run must reproduce the
// in-process reference bit for bit (determinism), and converge to the analytic solution of the
// monolithic system at the order the scheme predicts.
#include "solvers/testphysics/split_oscillator.hpp"
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swashplate::testing {
namespace {

using testphysics::MassParams;
using testphysics::Scheme;

constexpr double kK = 39.47841760435743;  // (2 pi)^2 N/m, as in oscillatorCase()
const MassParams kStructure{1.0, kK, kK, 1.0, 0.0, 1};
const MassParams kAero{1.0, kK, kK, 0.0, 0.0, 1};

Csv runOscillator(const TempDir& dir, const std::string& scheme, double dt, double end, int domain) {
  const auto case_file = dir / (scheme + ".case");
  writeFile(case_file, oscillatorCase(scheme, dt, end));
  const auto out = dir / ("out-" + scheme + "-" + std::to_string(dt));
  const auto r = runSwashplate({"run", case_file.string(), "--output", out.string(), "--domain", std::to_string(domain), "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return readCsv(out / "histories.csv");
}

void expectBitwiseEqual(const Csv& csv, const std::vector<testphysics::Sample>& reference) {
  ASSERT_EQ(csv.rows.size(), reference.size());
  const auto x1 = csv.column("mass1.x"), v1 = csv.column("mass1.v"), x2 = csv.column("mass2.x"),
             v2 = csv.column("mass2.v"), f = csv.column("mass2.force");
  for (std::size_t n = 0; n < reference.size(); ++n) {
    // %.17g round-trips doubles exactly, so equality here is bitwise equality of the states.
    ASSERT_EQ(csv.rows[n][x1], reference[n].x1) << "step " << n;
    ASSERT_EQ(csv.rows[n][v1], reference[n].v1) << "step " << n;
    ASSERT_EQ(csv.rows[n][x2], reference[n].x2) << "step " << n;
    ASSERT_EQ(csv.rows[n][v2], reference[n].v2) << "step " << n;
    // The aero's force channel at level n is F(n), which the structure holds over step n.
    ASSERT_EQ(csv.rows[n][f], reference[n].F) << "step " << n;
  }
}

TEST(OscillatorRun, SerialMatchesInProcessReferenceBitwise) {
  TempDir dir("osc-serial");
  const Csv csv = runOscillator(dir, "SERIAL", 1e-3, 0.5, 41);
  expectBitwiseEqual(csv, testphysics::runStaggered(kStructure, kAero, 1e-3, 500, Scheme::Serial));
}

TEST(OscillatorRun, ParallelMatchesInProcessReferenceBitwise) {
  TempDir dir("osc-parallel");
  const Csv csv = runOscillator(dir, "PARALLEL", 1e-3, 0.5, 42);
  expectBitwiseEqual(csv, testphysics::runStaggered(kStructure, kAero, 1e-3, 500, Scheme::Parallel));
}

double maxErrorX1(const Csv& csv) {
  const testphysics::MonolithicOscillator exact(kStructure, kAero);
  const auto t = csv.column("time"), x1 = csv.column("mass1.x");
  double e = 0.0;
  for (const auto& row : csv.rows) e = std::max(e, std::abs(row[x1] - exact.at(row[t]).x1));
  return e;
}

// Validation against the analytic solution of the monolithic two-mass system, over real
// processes. Theory (solvers/testphysics/split_oscillator.hpp): both explicit staggered schemes
// are first order; the parallel (Jacobi) scheme lags both coupling quantities and the serial
// (Gauss-Seidel) one only the force, so its error constant is larger, by 2.42 asymptotically for
// this system. Tolerances: observed order within 0.9..1.1; ratio within 5% of 2.42.
TEST(OscillatorValidation, ConvergesToMonolithicAtFirstOrder) {
  TempDir dir("osc-validation");
  const double dts[] = {2e-3, 1e-3, 5e-4};
  double serial[3], parallel[3];
  for (int i = 0; i < 3; ++i) {
    serial[i] = maxErrorX1(runOscillator(dir, "SERIAL", dts[i], 2.0, 43));
    parallel[i] = maxErrorX1(runOscillator(dir, "PARALLEL", dts[i], 2.0, 43));
  }
  for (int i = 0; i < 2; ++i) {
    const double order_serial = std::log2(serial[i] / serial[i + 1]);
    const double order_parallel = std::log2(parallel[i] / parallel[i + 1]);
    std::printf("dt %.1e -> %.1e: serial error %.4e -> %.4e (order %.3f), parallel %.4e -> %.4e (order %.3f)\n",
                dts[i], dts[i + 1], serial[i], serial[i + 1], order_serial, parallel[i], parallel[i + 1],
                order_parallel);
    EXPECT_NEAR(order_serial, 1.0, 0.1);
    EXPECT_NEAR(order_parallel, 1.0, 0.1);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(parallel[i], serial[i]);
    EXPECT_NEAR(parallel[i] / serial[i], 2.42, 0.05 * 2.42) << "dt " << dts[i];
  }
  // Converges: at dt = 5e-4 over 2 s the serial error is below 0.6% of the 1 m amplitude.
  EXPECT_LT(serial[2], 6e-3);
}

}  // namespace
}  // namespace swashplate::testing
