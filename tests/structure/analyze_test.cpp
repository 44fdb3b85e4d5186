// `swashplate analyze`: the real executable on the shipped analysis cases (scripts/gen_analysis_cases.py),
// its CSV numbers against closed forms, and bad input (message naming file, field and value; exit 2).
// In process inside the child (no DDS): each case takes well under a second.
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <complex>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

namespace swashplate::testing {
namespace {

const std::filesystem::path kCases = std::filesystem::path(SWASHPLATE_SOURCE_ROOT) / "cases";

// A CSV with a header row of names; cells as text (node names) or numbers.
struct Table {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  double number(std::size_t row, const std::string& name) const {
    const auto it = column.find(name);
    if (it == column.end()) throw std::runtime_error("no column " + name);
    return std::stod(rows.at(row).at(it->second));
  }
  const std::string& text(std::size_t row, const std::string& name) const { return rows.at(row).at(column.at(name)); }
};

Table readTable(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path.string());
  Table t;
  std::string line;
  bool header = true;
  while (std::getline(f, line)) {
    if (const auto hash = line.find("  #"); hash != std::string::npos) line.resize(hash);
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (header) {
      for (std::size_t i = 0; i < cells.size(); ++i) t.column[cells[i]] = i;
      header = false;
    } else if (!cells.empty()) {
      t.rows.push_back(cells);
    }
  }
  return t;
}

// The damped flap of hinged_blade_floquet.case in closed form: a rigid uniform blade of mass m from the hinge at
// e R to R = 1 m on a hub turning at W, flap damper for zeta: I_h b'' + c b' + I_h nu^2 W^2 b = 0 with
// I_h = m l^2/3, nu^2 = 1 + 3e/(2(1-e)).
struct HingedBlade {
  double e = 0.2, m = 10.0, l = 0.8, w = 2 * std::numbers::pi, zeta = 0.05;
  double ih = m * l * l / 3, nu = std::sqrt(1 + 1.5 * e / (1 - e)), c = 2 * zeta * ih * nu * w;
  std::complex<double> lambda() const { return {-c / (2 * ih), std::sqrt(nu * nu * w * w - c * c / (4 * ih * ih))}; }
};

// Runs `swashplate analyze CASE --output DIR`; expects exit 0.
void analyze(const std::string& name, const TempDir& dir) {
  const CommandResult r = runSwashplate({"analyze", (kCases / (name + ".case")).string(), "--output", dir.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("no coupling, no DDS"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "case.resolved.txt"));
  std::printf("%s", r.output.c_str());
}

// Issue 3 validation 3: (beta L)^2 sqrt(EI/(m L^4)), 0.5%; then the first lag mode.
TEST(AnalyzeValidation, CantileverModes) {
  TempDir dir("analyze_modes");
  analyze("cantilever_modes", dir);
  const Table t = readTable(dir / "modes.csv");
  ASSERT_EQ(t.rows.size(), 4u);
  const double L = 2.0, m = 2.0, ei2 = 100.0, ei3 = 4e4;
  const double betaL[3] = {1.8751, 4.6941, 7.8548};
  for (std::size_t k = 0; k < 3; ++k) {
    const double expected = betaL[k] * betaL[k] * std::sqrt(ei2 / (m * std::pow(L, 4))) / (2 * std::numbers::pi);
    EXPECT_NEAR(t.number(k, "frequency_hz") / expected - 1.0, 0.0, 5e-3) << "flap mode " << k + 1;
    EXPECT_GT(t.number(k, "share_uz") + t.number(k, "share_ry"), 0.99) << "a flap (z) mode";
    EXPECT_LT(std::abs(t.number(k, "damping_ratio")), 1e-8);
  }
  const double lag = betaL[0] * betaL[0] * std::sqrt(ei3 / (m * std::pow(L, 4))) / (2 * std::numbers::pi);
  EXPECT_NEAR(t.number(3, "frequency_hz") / lag - 1.0, 0.0, 5e-3);
  EXPECT_GT(t.number(3, "share_uy") + t.number(3, "share_rz"), 0.99) << "a lag (y) mode";
  // The shape of mode 1: tip largest, root clamped.
  const Table shape = readTable(dir / "mode_001.csv");
  ASSERT_EQ(shape.rows.size(), 21u);
  EXPECT_EQ(shape.text(0, "node"), "n0");
  EXPECT_EQ(shape.number(0, "uz_re"), 0.0);
  EXPECT_GT(std::abs(shape.number(20, "uz_re")), 0.5);
}

// Issue 3 validation 8: Euler buckling of a cantilever under a dead axial load, pi^2/4 EI/L^2, 1%.
TEST(AnalyzeValidation, CantileverBuckling) {
  TempDir dir("analyze_buckling");
  analyze("cantilever_buckling", dir);
  const Table t = readTable(dir / "buckling.csv");
  ASSERT_EQ(t.rows.size(), 1u);
  const double factor = t.number(0, "critical_load_factor");  // on P0 = EI/L^2
  EXPECT_NEAR(factor / (std::numbers::pi * std::numbers::pi / 4) - 1.0, 0.0, 5e-3) << factor;
  const Table shape = readTable(dir / "buckling_mode.csv");
  EXPECT_GT(std::abs(shape.number(20, "uz_re")), 0.5) << "buckles about the weak axis (bending in z)";
}

// Small-deflection cantilever: PL^3/(3EI) + PL/GA within 0.1%; the clamp's reaction balances the load.
TEST(AnalyzeValidation, CantileverStatic) {
  TempDir dir("analyze_static");
  analyze("cantilever_static", dir);
  const Table nodes = readTable(dir / "nodes.csv");
  ASSERT_EQ(nodes.rows.size(), 21u);
  const double P = 0.1, L = 2.0, ei = 100.0, ga = 1e8;
  const double tip = P * L * L * L / (3 * ei) + P * L / ga;
  EXPECT_EQ(nodes.text(20, "node"), "n20");
  EXPECT_NEAR(nodes.number(20, "uz_m") / tip - 1.0, 0.0, 1e-3) << nodes.number(20, "uz_m");
  const Table joints = readTable(dir / "joint_reactions.csv");
  ASSERT_EQ(joints.rows.size(), 1u);
  EXPECT_NEAR(joints.number(0, "fz_N"), -P, 1e-6 * P);
  EXPECT_NEAR(joints.number(0, "my_N_m"), P * L, 1e-3 * P * L);
}

// Steady rotation of a bar: u(L) = tan(kL)/k - L, root force EA (1/cos kL - 1), 0.1%.
TEST(AnalyzeValidation, RotatingBarSteady) {
  TempDir dir("analyze_steady");
  analyze("rotating_bar_steady", dir);
  const Table nodes = readTable(dir / "nodes.csv");
  const double k = 0.5, L = 1.0, ea = 400.0;
  EXPECT_NEAR(nodes.number(20, "ux_m") / (std::tan(k * L) / k - L) - 1.0, 0.0, 1e-3) << nodes.number(20, "ux_m");
  const Table joints = readTable(dir / "joint_reactions.csv");
  EXPECT_NEAR(joints.number(0, "fx_N") / (-ea * (1 / std::cos(k * L) - 1)) - 1.0, 0.0, 1e-3) << joints.number(0, "fx_N");
}

// Issue 3 validation 4: the rotating uniform cantilever's first flap mode, 0.5%, tracked by MAC.
TEST(AnalyzeValidation, RotatingBeamFanPlot) {
  TempDir dir("analyze_fan");
  analyze("rotating_beam_fan", dir);
  const Table t = readTable(dir / "fan_plot.csv");  // the format of scripts/plot_fan.py
  ASSERT_EQ(t.rows.size(), 21u);                    // 7 speeds x 3 modes
  const std::map<int, double> expected{{0, 3.5160}, {4, 5.5850}, {8, 9.2568}, {12, 13.1702}};
  int checked = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (t.number(i, "mode") != 0) continue;
    const auto it = expected.find(static_cast<int>(std::lround(t.number(i, "speed_rad_s"))));
    if (it == expected.end()) continue;
    EXPECT_NEAR(t.number(i, "frequency_rad_s") / it->second - 1.0, 0.0, 5e-3) << "lambda " << it->first;
    EXPECT_LT(std::abs(t.number(i, "damping_ratio")), 1e-8);
    ++checked;
  }
  EXPECT_EQ(checked, 4);
  const Table hz = readTable(dir / "fan_plot_hz.csv");
  EXPECT_NEAR(hz.number(20, "frequency_per_rev"), hz.number(20, "frequency_hz") * 2 * std::numbers::pi / 12.0, 1e-9);
}

// Implicit Floquet of a damped flap hinge: the multipliers exp(lambda T) of the closed-form
// rotating-frame eigenvalues, 0.5% of |mu|.
TEST(AnalyzeValidation, HingedBladeFloquet) {
  TempDir dir("analyze_floquet");
  analyze("hinged_blade_floquet", dir);
  const Table t = readTable(dir / "floquet.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  const std::complex<double> mu = std::exp(HingedBlade{}.lambda() * 1.0);  // T = 1 s
  for (std::size_t i = 0; i < 2; ++i) {
    const std::complex<double> found(t.number(i, "multiplier_real"), t.number(i, "multiplier_imag"));
    const std::complex<double> closest = std::abs(found - mu) < std::abs(found - std::conj(mu)) ? mu : std::conj(mu);
    EXPECT_LT(std::abs(found - closest) / std::abs(mu), 5e-3) << found << " vs " << mu;
    EXPECT_NEAR(t.number(i, "modulus") / std::abs(mu) - 1.0, 0.0, 5e-3);
  }
  EXPECT_LT(t.number(0, "multiplier_imag") * t.number(1, "multiplier_imag"), 0.0) << "a conjugate pair";
}

// MODAL about the steady rotation (rotating frame, Coriolis, the joints eliminated) on the hinged blade of
// hinged_blade_floquet.case with its analysis block switched: the closed-form damped flap mode, 0.5%.
TEST(AnalyzeValidation, HingedBladeModes) {
  TempDir dir("analyze_hinged_modes");
  std::string text = readFile(kCases / "hinged_blade_floquet.case");
  const std::string from = "analysis { kind: FLOQUET rotor_joint: \"shaft\" steps_per_period: 400 eigenvalues: 2 }";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), "analysis { kind: MODAL about: STEADY_ROTATION_EQUILIBRIUM rotor_joint: \"shaft\" }");
  writeFile(dir / "modes.case", text);
  const CommandResult r = runSwashplate({"analyze", (dir / "modes.case").string(), "--output", (dir / "out").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Table t = readTable(dir / "out" / "modes.csv");
  ASSERT_EQ(t.rows.size(), 1u);  // one free coordinate: the flap
  const HingedBlade b;
  const double damped = b.lambda().imag();
  EXPECT_NEAR(t.number(0, "frequency_hz") / (damped / (2 * std::numbers::pi)) - 1.0, 0.0, 5e-3);
  EXPECT_NEAR(t.number(0, "frequency_per_rev") / (damped / b.w) - 1.0, 0.0, 5e-3);
  EXPECT_NEAR(t.number(0, "damping_ratio") / b.zeta - 1.0, 0.0, 5e-3);
  EXPECT_EQ(t.text(0, "dominant_node"), "blade");
  EXPECT_EQ(t.text(0, "dominant_dof"), "ry");
}

// The BO105-like rotor's fan plot (bo105_hover.case's structure): at the rotor speed 44.4 rad/s the
// first lag group (four blades) at the published ~0.70/rev and the first flap group at 1.12/rev, 3% as
// in rotor_cases_test.cpp (published figures to two or three digits; the sections were tuned to them
// with a simpler beam estimate).
TEST(AnalyzeValidation, Bo105FanPlot) {
  TempDir dir("analyze_bo105");
  analyze("bo105_fan", dir);
  const Table t = readTable(dir / "fan_plot_hz.csv");
  ASSERT_EQ(t.rows.size(), 88u);  // 11 speeds x 8 modes
  int lag = 0, flap = 0;
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    if (std::abs(t.number(i, "speed_rad_s") - 44.4) > 1e-9) continue;
    const double per_rev = t.number(i, "frequency_per_rev");
    lag += std::abs(per_rev / 0.70 - 1.0) < 0.03;
    flap += std::abs(per_rev / 1.12 - 1.0) < 0.03;
    EXPECT_LT(std::abs(t.number(i, "damping_ratio")), 1e-6) << "no damping in the structure";
  }
  EXPECT_EQ(lag, 4);
  EXPECT_EQ(flap, 4);
}

// Bad input: the analysis block's errors name the file, the line, the field and the value; exit 2.
TEST(AnalyzeBadInput, ErrorsNameFieldAndValue) {
  TempDir dir("analyze_bad");
  const auto variant = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string text = readFile(kCases / (name + ".case"));
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    const auto path = dir / ("bad_" + std::to_string(std::hash<std::string>{}(to)) + ".case");
    writeFile(path, text);
    return runSwashplate({"analyze", path.string(), "--output", (dir / "out").string()});
  };
  struct Bad {
    std::string name, from, to, expect;
  };
  const std::vector<Bad> bad{
      {"rotating_beam_fan", "speed_count: 7", "speed_count: 1", "multibody.analysis.speed_count': expected 2..1000 speeds, found 1"},
      {"rotating_beam_fan", "rotor_joint: \"shaft\"", "rotor_joint: \"shift\"",
       "multibody.analysis.rotor_joint': expected the name of a joint of the model ('shaft'), found 'shift'"},
      {"cantilever_modes", "modes: 4", "modes: 4 speed: 3", "multibody.analysis.speed': expected unset: analysis MODAL does not use it"},
      {"cantilever_modes", "about: INITIAL", "about: STEADY_ROTATION_EQUILIBRIUM",
       "multibody.analysis.speed': expected a non-zero rotor speed"},
      {"hinged_blade_floquet", "eigenvalues: 2", "eigenvalues: 2 perturbation: 0.5",
       "multibody.analysis.perturbation': expected a perturbation in [0, 0.01) m or rad"},
      {"hinged_blade_floquet", "eigenvalues: 2", "eigenvalues: 2 axis { x: 1 }", "expected the rotor joint 'shaft''s axis (0, 0, 1)"},
      {"cantilever_buckling", "analysis { kind: BUCKLING buckling_max_load_factor: 4 }", "analysis { }",
       "multibody.analysis.kind': expected an analysis kind"},
  };
  for (const Bad& b : bad) {
    const CommandResult r = variant(b.name, b.from, b.to);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(b.expect), std::string::npos) << "expected '" << b.expect << "' in:\n" << r.output;
    EXPECT_NE(r.output.find(".case:"), std::string::npos) << "names the file and line:\n" << r.output;
  }
  // A case without an analysis block, and an unknown participant.
  const CommandResult none = runSwashplate({"analyze", (kCases / "bo105_hover.case").string(), "--output", (dir / "out").string()});
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("participants[0].multibody.analysis: expected an analysis block"), std::string::npos)
      << none.output;
  const CommandResult who = runSwashplate(
      {"analyze", (kCases / "cantilever_modes.case").string(), "--participant", "aero", "--output", (dir / "out").string()});
  EXPECT_EQ(who.exit_code, 2) << who.output;
  EXPECT_NE(who.output.find("--participant: expected the name of a multibody participant ('structure'), found 'aero'"),
            std::string::npos)
      << who.output;
  // A solver failure is reported with exit 1: buckling bracket that holds no stability loss.
  const CommandResult stable = variant("cantilever_buckling", "buckling_max_load_factor: 4", "buckling_max_load_factor: 2");
  EXPECT_EQ(stable.exit_code, 1) << stable.output;
  EXPECT_NE(stable.output.find("analysis failed: buckling: no stability loss bracketed"), std::string::npos) << stable.output;
}

}  // namespace
}  // namespace swashplate::testing
