#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "solvers/aero/strip/airfoil_table.hpp"

namespace swashplate::strip {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A small valid table: two Mach numbers for cl, one for cd and cm.
std::string validTable() {
  return "# test table\n"
         "c81 TEST 0012\n"
         "cl 2 3\n"
         "mach 0.0 0.5\n"
         "-180 0.0 0.0\n"
         "0    0.0 0.2   # camber-like offset at M = 0.5\n"
         "180  0.0 0.0\n"
         "cd 1 3\n"
         "mach 0.0\n"
         "-180 0.02\n"
         "0 0.01\n"
         "180 0.02\n"
         "cm 1 2\n"
         "mach 0.0\n"
         "-180 0.0\n"
         "180 0.0\n";
}

AirfoilTableError parseError(const std::string& text) {
  std::istringstream in(text);
  try {
    AirfoilTable::parse(in, "bad.c81");
  } catch (const AirfoilTableError& e) {
    return e;
  }
  ADD_FAILURE() << "no error thrown";
  return AirfoilTableError("", 0, "", "");
}

std::string replaceLine(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(AirfoilTable, ParsesAndInterpolatesBilinearly) {
  std::istringstream in(validTable());
  const AirfoilTable t = AirfoilTable::parse(in, "ok.c81");
  EXPECT_EQ(t.name(), "TEST 0012");
  // cl at alpha 0: 0 at M 0, 0.2 at M 0.5 -> 0.1 at M 0.25; alpha 90: half way to the 180 row.
  EXPECT_DOUBLE_EQ(t.evaluate(0.0, 0.25).cl, 0.1);
  EXPECT_DOUBLE_EQ(t.evaluate(90.0 * kDeg, 0.25).cl, 0.05);
  // Mach clamped above the grid, cd with a single Mach column is Mach-independent.
  EXPECT_DOUBLE_EQ(t.evaluate(0.0, 0.9).cl, 0.2);
  EXPECT_DOUBLE_EQ(t.evaluate(90.0 * kDeg, 0.7).cd, 0.015);
  // Angles wrap: 360 + 90 deg is 90 deg.
  EXPECT_NEAR(t.evaluate(450.0 * kDeg, 0.25).cl, 0.05, 1e-15);
}

TEST(AirfoilTable, WriteParseRoundTrip) {
  const AirfoilTable t = makeLinearTable(2.0 * std::numbers::pi, 0.01, {0.0, 0.3, 0.6}, 5.0);
  std::stringstream io;
  t.write(io);
  const AirfoilTable back = AirfoilTable::parse(io, "roundtrip");
  EXPECT_EQ(back.cl().values(), t.cl().values());
  EXPECT_EQ(back.cd().values(), t.cd().values());
  EXPECT_EQ(back.cl().mach(), t.cl().mach());
}

TEST(AirfoilTableErrors, NonMonotonicAngle) {
  const auto e = parseError(replaceLine(validTable(), "0 0.01\n", "-190 0.01\n"));
  EXPECT_EQ(e.source(), "bad.c81");
  EXPECT_EQ(e.line(), 11);
  EXPECT_EQ(e.value(), "-190");
  EXPECT_NE(e.expected().find("strictly increasing"), std::string::npos);
  const std::string what = e.what();
  EXPECT_NE(what.find("bad.c81:11"), std::string::npos) << what;
  EXPECT_NE(what.find("-190"), std::string::npos) << what;
}

TEST(AirfoilTableErrors, MissingColumn) {
  const auto e = parseError(replaceLine(validTable(), "0    0.0 0.2", "0    0.0"));
  EXPECT_EQ(e.line(), 6);
  EXPECT_NE(e.expected().find("3 columns"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("bad.c81:6"), std::string::npos) << e.what();
}

TEST(AirfoilTableErrors, WrongRowCount) {
  // Header announces 4 rows, only 3 follow: the next block header is read where a row belongs.
  const auto e = parseError(replaceLine(validTable(), "cl 2 3", "cl 2 4"));
  EXPECT_EQ(e.line(), 8);
  EXPECT_EQ(e.value(), "cd");
  EXPECT_NE(e.expected().find("row 4 of 4"), std::string::npos) << e.what();
}

TEST(AirfoilTableErrors, WrongMachCount) {
  const auto e = parseError(replaceLine(validTable(), "mach 0.0 0.5", "mach 0.0"));
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.expected().find("2 Mach numbers"), std::string::npos) << e.what();
}

TEST(AirfoilTableErrors, NaN) {
  const auto e = parseError(replaceLine(validTable(), "0 0.01\n", "0 nan\n"));
  EXPECT_EQ(e.line(), 11);
  EXPECT_EQ(e.value(), "nan");
  EXPECT_NE(e.expected().find("finite"), std::string::npos) << e.what();
}

TEST(AirfoilTableErrors, NotANumber) {
  const auto e = parseError(replaceLine(validTable(), "0 0.01\n", "0 0.0x1\n"));
  EXPECT_EQ(e.line(), 11);
  EXPECT_EQ(e.value(), "0.0x1");
}

TEST(AirfoilTableErrors, RangeMustBeFull) {
  const auto e = parseError(replaceLine(validTable(), "-180 0.02", "-170 0.02"));
  EXPECT_EQ(e.line(), 10);
  EXPECT_EQ(e.value(), "-170");
  EXPECT_NE(e.expected().find("-180"), std::string::npos);
}

TEST(AirfoilTableErrors, MissingBlock) {
  std::string text = validTable();
  text = text.substr(0, text.find("cm 1 2"));
  const auto e = parseError(text);
  EXPECT_NE(e.expected().find("'cm' block"), std::string::npos) << e.what();
  EXPECT_EQ(e.source(), "bad.c81");
}

TEST(AirfoilTableErrors, MissingFileNamesThePath) {
  try {
    AirfoilTable::load("/nonexistent/naca.c81");
    FAIL();
  } catch (const AirfoilTableError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/naca.c81"), std::string::npos);
  }
}

TEST(AirfoilTable, ShippedLinearTableLoads) {
  const AirfoilTable t = AirfoilTable::load(std::string(SWASHPLATE_STRIP_DATA_DIR) + "/linear_2pi.c81");
  EXPECT_NEAR(t.evaluate(5.0 * kDeg, 0.3).cl, 2.0 * std::numbers::pi * 5.0 * kDeg, 1e-12);
}

}  // namespace
}  // namespace swashplate::strip
