#include "hub/case/diagnostic.hpp"

#include <string>

#include <gtest/gtest.h>

namespace swashplate::cases {
namespace {

TEST(Diagnostic, FormatWithEverything) {
  const Diagnostic d{"a.case", 3, 7, "participants[1].name", "expected x, found y"};
  EXPECT_EQ(d.format(), "a.case:3:7: field 'participants[1].name': expected x, found y");
}

TEST(Diagnostic, FormatOmitsUnknownParts) {
  EXPECT_EQ((Diagnostic{"a.case", 3, 0, "time", "m"}).format(), "a.case:3: field 'time': m");
  EXPECT_EQ((Diagnostic{"a.case", 0, 0, "time", "m"}).format(), "a.case: field 'time': m");
  EXPECT_EQ((Diagnostic{"a.case", 2, 5, "", "m"}).format(), "a.case:2:5: m");
  EXPECT_EQ((Diagnostic{"a.case", 0, 0, "", "m"}).format(), "a.case: m");
}

TEST(CaseInvalid, WhatListsEveryDiagnosticOnItsOwnLine) {
  const CaseInvalid error({Diagnostic{"a.case", 1, 2, "", "first"}, Diagnostic{"a.case", 4, 0, "f", "second"}});
  EXPECT_STREQ(error.what(), "a.case:1:2: first\na.case:4: field 'f': second");
  ASSERT_EQ(error.diagnostics().size(), 2U);
  EXPECT_EQ(error.diagnostics()[1].message, "second");
}

}  // namespace
}  // namespace swashplate::cases
