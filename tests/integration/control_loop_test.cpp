// The control path over real processes: a PD controller server reads the structure's sensors and
// returns an actuator force that the structure applies. The closed loop (split oscillator with
// u = -kp x1 - kd v1 on mass 1) has an analytic solution: the monolithic 2-DOF system with
// stiffness k1 + kp and damping kd on mass 1, integrated exactly by the matrix exponential.
#include "tests/support/run_support.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>

namespace swashplate::testing {
namespace {

constexpr double kK = 39.47841760435743;  // (2 pi)^2 N/m
constexpr double kKp = 20.0;              // N/m
constexpr double kKd = 2.0;               // N s/m

std::string closedLoopCase(double dt, double end) {
  std::string text = oscillatorCase("SERIAL", dt, end);
  const std::string structure_config = "x0: 1 v0: 0 }";
  text.replace(text.find(structure_config), structure_config.size(), "x0: 1 v0: 0 actuator: \"pd.force\" }");
  text += fmt::format(R"(participants {{
  name: "pd" role: CONTROL model: "pd"
  pd_controller {{ position_sensor: "mass1.x" rate_sensor: "mass1.v" kp: {} kd: {} actuator: "force" unit: "N" }}
}}
)",
                      kKp, kKd);
  return text;
}

// x1(t) of the closed loop with the controller acting continuously.
double exactX1(double t) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();  // state x1, x2, v1, v2; unit masses
  a(0, 2) = a(1, 3) = 1.0;
  a(2, 0) = -(kK + kK + kKp);
  a(2, 1) = kK;
  a(2, 2) = -kKd;
  a(3, 0) = kK;
  a(3, 1) = -(kK + kK);
  const Eigen::Vector4d x0(1.0, 0.0, 0.0, 0.0);
  const Eigen::Matrix4d at = a * t;
  return (at.exp() * x0)(0);
}

double maxError(const Csv& csv) {
  const auto t = csv.column("time"), x1 = csv.column("mass1.x");
  double e = 0.0;
  for (const auto& row : csv.rows) e = std::max(e, std::abs(row[x1] - exactX1(row[t])));
  return e;
}

// Validation: the sampled, held controller converges to the continuous closed loop at first
// order in dt (zero-order hold and one-step lag: O(dt)). Tolerance: order within 0.8..1.2, and
// the error at dt = 5e-4 below 1% of the 1 m initial displacement.
TEST(ControlLoopValidation, PdClosedLoopConvergesToAnalytic) {
  TempDir dir("control-loop");
  double errors[2];
  const double dts[2] = {1e-3, 5e-4};
  for (int i = 0; i < 2; ++i) {
    writeFile(dir / "c.case", closedLoopCase(dts[i], 3.0));
    const auto out = dir / fmt::format("out{}", i);
    const auto r = runSwashplate({"run", (dir / "c.case").string(), "--output", out.string(), "--domain", "62", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Csv csv = readCsv(out / "histories.csv");
    ASSERT_NO_THROW((void)csv.column("pd.force"));  // actuators are recorded
    errors[i] = maxError(csv);
    // The actuator recorded at level n is -kp x1(n) - kd v1(n): exact, bit for bit.
    const auto x1 = csv.column("mass1.x"), v1 = csv.column("mass1.v"), u = csv.column("pd.force");
    for (const auto& row : csv.rows) ASSERT_EQ(row[u], -kKp * row[x1] - kKd * row[v1]);
  }
  const double order = std::log2(errors[0] / errors[1]);
  std::printf("closed loop: max |x1 error| %.4e (dt 1e-3), %.4e (dt 5e-4), order %.3f\n", errors[0], errors[1], order);
  EXPECT_NEAR(order, 1.0, 0.2);
  EXPECT_LT(errors[1], 0.01);
}

TEST(ControlLoop, UnknownActuatorFailsNamingIt) {
  TempDir dir("control-bad");
  std::string text = closedLoopCase(1e-3, 0.1);
  text.replace(text.find("actuator: \"pd.force\""), 20, "actuator: \"pd.torque\"");
  writeFile(dir / "c.case", text);
  const auto r = runSwashplate({"run", (dir / "c.case").string(), "--output", (dir / "out").string(), "--domain", "63", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("actuator 'pd.torque' is published by no controller"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace swashplate::testing
