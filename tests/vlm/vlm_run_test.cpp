// The vortex-lattice aero server and the prescribed-rotor player as real processes over loopback
// DDS (`swashplate run`), on DDS domains 120..126, one per test.
#include "tests/support/run_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <algorithm>
#include <array>
#include <map>
#include <sstream>
#include <vector>
#include <string>
#include <utility>
#include <vector>

namespace swashplate::testing {
namespace {

std::filesystem::path sourceRoot() { return SWASHPLATE_SOURCE_ROOT; }
std::filesystem::path hoverCase() { return sourceRoot() / "cases" / "vlm_hover.case"; }
bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// The rotor of cases/vlm_hover.case (that of strip_hover.case): sigma = 0.08, 6 deg collective.
constexpr double kSigma = 0.08;
constexpr double kTheta = 6.0 * std::numbers::pi / 180.0;  // rad

// Uniform-inflow blade-element momentum closed form, CT = sigma a/2 (theta/3 - lambda/2),
// lambda = sqrt(CT/2), a = 2 pi: 2 lambda^2 + (sigma a/4) lambda - sigma a theta/6 = 0.
double closedFormHoverCt() {
  const double sigma_a = kSigma * 2.0 * std::numbers::pi;
  const double b = sigma_a / 4.0;
  const double lambda = (-b + std::sqrt(b * b + 8.0 * sigma_a * kTheta / 6.0)) / 4.0;
  return 2.0 * lambda * lambda;
}

TEST(VlmValidation, HoverCtAgainstMomentumTheory) {
  TempDir dir("vlm-hover");
  const auto start = std::chrono::steady_clock::now();
  const auto r = runSwashplate({"run", hoverCase().string(), "--output", (dir / "out").string(), "--domain", "120", "-q"});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = readCsv(dir / "out" / "histories.csv");
  ASSERT_EQ(csv.rows.size(), 246u);  // levels 0..245 of 22.5 deg
  EXPECT_EQ(csv.units[csv.column("aero.ct")], "-");
  EXPECT_EQ(csv.units[csv.column("aero.gamma_r75")], "m^2/s");
  // Mean over the last quarter revolution (one blade passage of 4 blades: 4 steps of 22.5 deg).
  constexpr std::size_t kPassage = 4;
  double ct = 0.0, cq = 0.0;
  for (std::size_t k = csv.rows.size() - kPassage; k < csv.rows.size(); ++k) {
    ct += csv.rows[k][csv.column("aero.ct")] / kPassage;
    cq += csv.rows[k][csv.column("aero.cq")] / kPassage;
  }
  const double ct_ref = closedFormHoverCt();
  // After the first revolution (16 steps): the wake is one turn long and induces little yet.
  const double ct_rev1 = csv.rows[16][csv.column("aero.ct")];
  const double error = ct / ct_ref - 1.0;
  std::printf("[vlm hover over DDS] CT = %.5e (after 1 rev %.5e) vs closed form %.5e (err %+.2f%%); "
              "CQ = %.4e (closed-form induced CT lambda %.4e); alpha_r75 %.2f deg; run %.2f s\n",
              ct, ct_rev1, ct_ref, 100.0 * error, cq, ct_ref * std::sqrt(ct_ref / 2.0),
              csv.rows.back()[csv.column("aero.alpha_r75")], seconds);
  // A young wake induces less than the momentum value, so CT starts well above it.
  EXPECT_GT(ct_rev1, 1.2 * ct_ref);
  // TOLERANCE 3%. The wake descends at the momentum induced velocity (cases/vlm_hover.case), so
  // the lattice reproduces momentum theory up to two corrections of opposite sign: tip loss (4
  // blades, lambda = 0.042: Prandtl B = 1 - sqrt(2 CT)/N = 0.979, a few % less CT) and the 4R wake
  // (the missing far wake, R^2/(2 L^2) = 3% of the inflow, is about 4.5% more CT). Measured here:
  // +0.5% at 4R (15 and 22.5 deg steps alike), and -0.2% extrapolated to an infinite wake (CT - CT_inf ~ 1/L^2 between 2R and
  // 4R). 3% still catches a wrong wake speed (2 v: about +15%) or lost blade interaction.
  EXPECT_NEAR(error, 0.0, 0.03);
  // Induced power: CQ above the ideal CT lambda (non-uniform inflow, tip loss), below 1.25 of it.
  const double cq_ideal = ct_ref * std::sqrt(ct_ref / 2.0);
  EXPECT_GT(cq, cq_ideal);
  EXPECT_LT(cq, 1.25 * cq_ideal);
  // The sample section sees positive lift: alpha (docs/FRAMES.md sign) between 0 and the collective.
  EXPECT_GT(csv.rows.back()[csv.column("aero.alpha_r75")], 0.0);
  EXPECT_LT(csv.rows.back()[csv.column("aero.alpha_r75")], 6.0);

  // VTK output once a revolution (vtk_interval: 16): levels 0, 16, ..., 240 in the run's output
  // folder (the --output override reaches the server through the resolved case), and the
  // collection lists them all; the last wake holds every shed row (15 revolutions, no truncation).
  const auto vtk = dir / "out" / "vtk" / "aero";
  const std::string pvd = readFile(vtk / "vlm.pvd");
  for (int level = 0; level <= 240; level += 16) {
    char name[32];
    std::snprintf(name, sizeof name, "wake_%06d.vtp", level);
    EXPECT_TRUE(std::filesystem::exists(vtk / name)) << name;
    EXPECT_TRUE(contains(pvd, name)) << name;
  }
  EXPECT_FALSE(std::filesystem::exists(vtk / "wake_000001.vtp"));
  // 4 blades x 241 node rows (levels 0..240) x 9 spanwise nodes.
  EXPECT_TRUE(contains(readFile(vtk / "wake_000240.vtp"), "NumberOfPoints=\"8676\"")) << "wake size";
}

// The values of the VTK DataArray called `name` in an ASCII file of solvers/aero/vlm/vtk_output.
std::vector<double> vtkArray(const std::string& xml, const std::string& name) {
  const auto at = xml.find("Name=\"" + name + "\"");
  if (at == std::string::npos) return {};
  const auto begin = xml.find('>', at) + 1;
  std::stringstream s(xml.substr(begin, xml.find("</DataArray>", begin) - begin));
  std::vector<double> v;
  for (double x; s >> x;) v.push_back(x);
  return v;
}

TEST(VlmFreeWakeValidation, TipVortexFollowsLandgrebe) {
  // cases/vlm_hover_free_wake.case: 4 blades, R = 5 m, sigma = 0.08, -8 deg twist, 6 revolutions
  // of free wake at 10 deg steps. Landgrebe's generalized wake (an empirical fit to hover
  // measurements, scripts/plot_wake.py has the formulas) at the run's own CT:
  //   z/R = k1 psi before the next blade passes (psi < 2 pi/N), then k2 per radian;
  //   r/R = 0.78 + 0.22 exp(-(0.145 + 27 CT) psi).
  // TOLERANCE over wake ages 60..360 deg, before the young tip vortex reaches the starting vortex
  // that six revolutions have not carried away: blade-mean radius within 0.03 R (measured 0.015 R)
  // and height within 0.07 R (measured 0.057 R: the descent is close to Landgrebe's up to 300 deg
  // and runs about 20% fast at 360 deg, where the starting vortex below adds downwash). A wrong
  // induced velocity (2x or 0.5x) moves the height at 360 deg by 0.15 R or more.
  TempDir dir("vlm-free-wake");
  const auto r = runSwashplate({"run", (sourceRoot() / "cases" / "vlm_hover_free_wake.case").string(), "--output",
                                (dir / "out").string(), "--domain", "122", "-q"},
                               std::chrono::seconds(240));  // about 40 s on a quiet machine, 75 s loaded
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv csv = readCsv(dir / "out" / "histories.csv");
  ASSERT_EQ(csv.rows.size(), 217u);
  double ct = 0.0;  // mean over the last revolution (36 steps)
  for (std::size_t k = csv.rows.size() - 36; k < csv.rows.size(); ++k) ct += csv.rows[k][csv.column("aero.ct")] / 36.0;
  EXPECT_GT(ct, 2.5e-3);
  EXPECT_LT(ct, 4.5e-3);

  const std::string wake = readFile(dir / "out" / "vtk" / "aero" / "wake_000216.vtp");
  const auto points = vtkArray(wake, "Points\" NumberOfComponents=\"3");
  const auto age = vtkArray(wake, "age");
  const auto span_node = vtkArray(wake, "span_node");
  ASSERT_EQ(points.size(), 3 * age.size());
  ASSERT_EQ(span_node.size(), age.size());
  constexpr double kR = 5.0, kOmega = 30.0, kTwist = -8.0, kBlades = 4.0;  // kSigma: 0.08, as above
  const double k1 = -0.25 * (ct / kSigma + 0.001 * kTwist), k2 = -(1.41 + 0.0141 * kTwist) * std::sqrt(ct / 2.0);
  const double lambda = 0.145 + 27.0 * ct, first = 2.0 * std::numbers::pi / kBlades;
  const double tip = *std::max_element(span_node.begin(), span_node.end());
  // Mean over the four blades' tip nodes of each wake age (the blades' vortices differ slightly:
  // the free wake does not keep the four-fold symmetry exactly).
  std::map<long, std::array<double, 3>> by_age;  // deg -> (sum r/R, sum z/R, count)
  for (std::size_t i = 0; i < age.size(); ++i) {
    const long deg = std::lround(age[i] * kOmega * 180.0 / std::numbers::pi);
    if (span_node[i] != tip || deg < 60 || deg > 360) continue;
    auto& a = by_age[deg];
    a[0] += std::hypot(points[3 * i], points[3 * i + 1]) / kR;
    a[1] += points[3 * i + 2] / kR;
    a[2] += 1.0;
  }
  double worst_r = 0.0, worst_z = 0.0;
  for (const auto& [deg, a] : by_age) {
    const double psi = static_cast<double>(deg) * std::numbers::pi / 180.0;
    const double r_ref = 0.78 + 0.22 * std::exp(-lambda * psi);
    const double z_ref = psi < first ? k1 * psi : k1 * first + k2 * (psi - first);
    EXPECT_EQ(a[2], kBlades) << deg << " deg";
    worst_r = std::max(worst_r, std::abs(a[0] / a[2] - r_ref));
    worst_z = std::max(worst_z, std::abs(a[1] / a[2] - z_ref));
  }
  std::printf("[vlm free-wake hover] CT %.4e; blade-mean tip vortex over 60..360 deg of wake age: worst "
              "|r - r_L| = %.4f R, worst |z - z_L| = %.4f R\n", ct, worst_r, worst_z);
  EXPECT_EQ(by_age.size(), 31u);  // ages 60, 70, ..., 360 deg
  EXPECT_LT(worst_r, 0.03);
  EXPECT_LT(worst_z, 0.07);
}

TEST(VlmBadInput, ZeroChordwisePanelsFailsNamingTheField) {
  TempDir dir("vlm-panels");
  std::string text = readFile(hoverCase());
  const std::string panels = "chordwise_panels: 1";
  ASSERT_NE(text.find(panels), std::string::npos);
  text.replace(text.find(panels), panels.size(), "chordwise_panels: 0");
  const std::string path = "../solvers/aero/strip/data/linear_2pi.c81";  // absolute from the copy
  text.replace(text.find(path), path.size(), (sourceRoot() / "solvers/aero/strip/data/linear_2pi.c81").string());
  writeFile(dir / "bad.case", text);
  const auto r = runSwashplate({"run", (dir / "bad.case").string(), "--output", (dir / "out").string(), "--domain",
                                "121", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "'aero'")) << r.output;
  EXPECT_TRUE(contains(r.output, "vlm_aero.chordwise_panels must be >= 1")) << r.output;
  // The server's FAILED report at INITIALIZE stops the run (not a startup timeout, not a hang).
  const std::string summary = readFile(dir / "out" / "summary.txt");
  EXPECT_TRUE(contains(summary, "stopped before step 0 [aero]: aero reported FAILED")) << summary;
  EXPECT_TRUE(contains(summary, "chordwise_panels")) << summary;
}

// cases/vlm_hover.case with each `from` replaced by its `to`, written to dir/name (the airfoil
// path made absolute, since the copy lives elsewhere).
std::filesystem::path hoverCaseWith(const TempDir& dir, const std::string& name,
                                    const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = readFile(hoverCase());
  for (const auto& [from, to] : edits) {
    EXPECT_NE(text.find(from), std::string::npos) << from;
    if (text.find(from) != std::string::npos) text.replace(text.find(from), from.size(), to);
  }
  const std::string path = "../solvers/aero/strip/data/linear_2pi.c81";
  text.replace(text.find(path), path.size(), (sourceRoot() / "solvers/aero/strip/data/linear_2pi.c81").string());
  writeFile(dir / name, text);
  return dir / name;
}

// Tree-code and far-wake options (DDS domains 123, 124, 126).
TEST(VlmBadInput, TreeOptionsOutOfRangeFailNamingTheField) {
  TempDir dir("vlm-tree-bad");
  const std::string vtk = "vtk_interval: 16";
  const auto theta = hoverCaseWith(dir, "theta.case", {{vtk, "tree: true tree_theta: 1.5"}});
  auto r = runSwashplate({"run", theta.string(), "--output", (dir / "out1").string(), "--domain", "123", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "vlm_aero.tree_theta must be in [0, 1)")) << r.output;
  const auto no_tree = hoverCaseWith(dir, "no_tree.case", {{vtk, "tree_theta: 0.3"}});
  r = runSwashplate({"run", no_tree.string(), "--output", (dir / "out2").string(), "--domain", "124", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "set vlm_aero.tree: true")) << r.output;
  // The far wake continues a wake of set length (DDS domain 126).
  const auto far = hoverCaseWith(dir, "far.case", {{"max_wake_rows: 241", "far_wake_revolutions: 20"}});
  r = runSwashplate({"run", far.string(), "--output", (dir / "out3").string(), "--domain", "126", "-q"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "vlm_aero.far_wake_revolutions and prescribed_start continue a wake of set length"))
      << r.output;
}

TEST(VlmTree, HoverWithTheTreeMatchesTheDirectKernel) {
  TempDir dir("vlm-tree");
  const std::string vtk = "vtk_interval: 16";
  // Two revolutions (end 1.6 s of 3.2) keep the pair of runs short; the wake is then 2R long.
  const std::string end = "end: 3.2";
  const auto direct = hoverCaseWith(dir, "direct.case", {{vtk, ""}, {end, "end: 1.6"}});
  const auto tree = hoverCaseWith(dir, "tree.case", {{vtk, "tree: true tree_check_samples: 20"}, {end, "end: 1.6"}});
  auto r = runSwashplate({"run", direct.string(), "--output", (dir / "direct").string(), "--domain", "125", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = runSwashplate({"run", tree.string(), "--output", (dir / "tree").string(), "--domain", "125", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Csv a = readCsv(dir / "direct" / "histories.csv");
  const Csv b = readCsv(dir / "tree" / "histories.csv");
  ASSERT_EQ(a.rows.size(), b.rows.size());
  const double ct_a = a.rows.back()[a.column("aero.ct")], ct_b = b.rows.back()[b.column("aero.ct")];
  std::printf("[vlm tree] CT direct %.6e, tree %.6e (%+.2e)\n", ct_a, ct_b, ct_b / ct_a - 1.0);
  // TOLERANCE 1e-4 relative: the tree's velocity error is below 1e-4 of the largest induced speed
  // (vlm_tree_error) and CT integrates the bound-vortex velocities, mostly the free stream and
  // the blade's own motion; 1e-4 still catches a tree that is not used (CT identical: checked
  // below) or a wrong far field (a sign or order error moves CT by percents).
  EXPECT_NEAR(ct_b / ct_a - 1.0, 0.0, 1e-4);
  EXPECT_NE(ct_a, ct_b) << "the tree case ran the direct kernel";
}

}  // namespace
}  // namespace swashplate::testing
