#include "hub/case/case_loader.hpp"

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

namespace swashplate::cases {
namespace {

// Parses `text` expecting exactly one diagnostic and returns it.
Diagnostic parseError(const std::string& text) {
  try {
    parseCase(text, "inline.case");
  } catch (const CaseInvalid& error) {
    EXPECT_EQ(error.diagnostics().size(), 1U) << error.what();
    if (!error.diagnostics().empty()) return error.diagnostics().front();
  }
  ADD_FAILURE() << "expected CaseInvalid for:\n" << text;
  return {};
}

TEST(CaseLoader, ParsesValidText) {
  const LoadedCase loaded = parseCase("name: \"osc\"\ntime { start: 0 end: 2 dt: 0.5 }\n", "inline.case");
  EXPECT_EQ(loaded.value.name(), "osc");
  EXPECT_DOUBLE_EQ(loaded.value.time().end(), 2.0);
  EXPECT_EQ(loaded.file, "inline.case");
}

TEST(CaseLoader, SyntaxErrorGivesFileLineColumn) {
  // 'x' where a double is expected: line 2, column 12 (1-based).
  const Diagnostic d = parseError("name: \"osc\"\ntime { dt: \"x\" }\n");
  EXPECT_EQ(d.file, "inline.case");
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 12);
  EXPECT_NE(d.message.find("Expected double"), std::string::npos) << d.message;
  EXPECT_EQ(d.format().rfind("inline.case:2:12: ", 0), 0U) << d.format();
}

TEST(CaseLoader, UnterminatedBlockIsReported) {
  const Diagnostic d = parseError("name: \"osc\"\ntime { dt: 1\n");
  EXPECT_EQ(d.line, 3);
  EXPECT_GT(d.column, 0);
}

TEST(CaseLoader, UnknownFieldIsNamedAndPointedAt) {
  const Diagnostic d = parseError("name: \"osc\"\n  nme: \"b\"\n");
  EXPECT_EQ(d.field, "nme");
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 3);  // at the name, not at the ':' after it
  EXPECT_NE(d.message.find("no field named \"nme\""), std::string::npos) << d.message;
  EXPECT_EQ(d.format().rfind("inline.case:2:3: field 'nme': ", 0), 0U) << d.format();
}

TEST(CaseLoader, UnknownFieldInNestedMessageNamesItsType) {
  const Diagnostic d = parseError("participants {\n  name: \"s\"\n  mdoel: \"null\"\n}\n");
  EXPECT_EQ(d.field, "mdoel");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 3);
  EXPECT_NE(d.message.find("swashplate.casefile.Participant"), std::string::npos) << d.message;
}

TEST(CaseLoader, UnknownEnumValueIsNamed) {
  // protobuf reports this on the next token's line; the diagnostic points at the value itself.
  const Diagnostic d = parseError("participants {\n  role: STRUCTUR\n}\n");
  EXPECT_EQ(d.field, "role");
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 9);
  EXPECT_NE(d.message.find("STRUCTUR"), std::string::npos) << d.message;
}

TEST(CaseLoader, RepeatedSingularFieldIsNamed) {
  const Diagnostic d = parseError("name: \"a\"\nname: \"b\"\n");
  EXPECT_EQ(d.field, "name");
  EXPECT_EQ(d.line, 2);
  EXPECT_EQ(d.column, 1);
}

TEST(CaseLoader, TwoConfigBlocksNameTheSecond) {
  const Diagnostic d = parseError("participants {\n  oscillator_mass {}\n  null_physics {}\n}\n");
  EXPECT_EQ(d.field, "null_physics");
  EXPECT_EQ(d.line, 3);
  EXPECT_EQ(d.column, 3);
}

TEST(CaseLoader, LocatorAnswersFieldPaths) {
  const LoadedCase loaded = parseCase(
      "name: \"osc\"\n"                               // 1
      "participants {\n"                              // 2
      "  name: \"a\"\n"                               // 3
      "}\n"                                           // 4
      "participants { name: \"b\" role: AERO }\n"     // 5
      "surfaces {\n"                                  // 6
      "  stations { chord: 1 }\n"                     // 7
      "  stations {\n"                                // 8
      "    chord: 2\n"                                // 9
      "  }\n"                                         // 10
      "}\n"                                           // 11
      "output { channels: [\"a.x\",\n \"b.y\"] }\n",  // 12-13
      "inline.case");
  const FieldLocator& at = loaded.locator;
  EXPECT_EQ(at.locate("name"), (SourceLocation{1, 1}));
  EXPECT_EQ(at.line("participants"), 2);
  EXPECT_EQ(at.line("participants[0]"), 2);
  EXPECT_EQ(at.locate("participants[0].name"), (SourceLocation{3, 3}));
  EXPECT_EQ(at.locate("participants[1].role"), (SourceLocation{5, 26}));
  EXPECT_EQ(at.line("surfaces[0].stations[1].chord"), 9);
  EXPECT_EQ(at.line("surfaces[0].stations[0].chord"), 7);
  // Absent fields are unknown; nearest() falls back to the enclosing block.
  EXPECT_EQ(at.line("time"), 0);
  EXPECT_EQ(at.line("participants[0].role"), 0);
  EXPECT_EQ(at.nearest("participants[0].role").line, 2);
  EXPECT_EQ(at.nearest("time.dt").line, 0);
  // List syntax records one location for the whole list.
  EXPECT_EQ(at.line("output.channels[0]"), 12);
  EXPECT_EQ(at.nearest("output.channels[1]").line, 12);
}

TEST(CaseLoader, ParentPath) {
  EXPECT_EQ(parentPath("a[1].b"), "a[1]");
  EXPECT_EQ(parentPath("a[1]"), "a");
  EXPECT_EQ(parentPath("a"), "");
  EXPECT_EQ(parentPath("a.b.c"), "a.b");
}

class CaseFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("hub_case_tests_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  std::filesystem::path dir_;
};

TEST_F(CaseFileTest, LoadsFromDisk) {
  const auto path = write("ok.case", "name: \"disk\"\n");
  EXPECT_EQ(loadCaseText(path).name(), "disk");
  const LoadedCase loaded = loadCase(path);
  EXPECT_EQ(loaded.file, path);
  EXPECT_EQ(loaded.locator.line("name"), 1);
}

TEST_F(CaseFileTest, ErrorsNameTheFile) {
  const auto path = write("bad.case", "name: \"disk\"\nbogus: 1\n");
  try {
    loadCaseText(path);
    FAIL() << "expected CaseInvalid";
  } catch (const CaseInvalid& error) {
    ASSERT_EQ(error.diagnostics().size(), 1U);
    EXPECT_EQ(error.diagnostics()[0].file, path.string());
    EXPECT_EQ(error.diagnostics()[0].line, 2);
    EXPECT_EQ(error.diagnostics()[0].field, "bogus");
  }
}

TEST_F(CaseFileTest, MissingFileIsADiagnostic) {
  const auto path = dir_ / "missing.case";
  try {
    loadCase(path);
    FAIL() << "expected CaseInvalid";
  } catch (const CaseInvalid& error) {
    ASSERT_EQ(error.diagnostics().size(), 1U);
    EXPECT_EQ(error.diagnostics()[0].file, path.string());
    EXPECT_EQ(error.diagnostics()[0].line, 0);
    EXPECT_NE(error.diagnostics()[0].message.find("cannot read case file"), std::string::npos);
  }
  EXPECT_THROW(loadCase(dir_), CaseInvalid);  // a directory is not a case file
}

}  // namespace
}  // namespace swashplate::cases
