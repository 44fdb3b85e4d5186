add_executable(hub_case_tests
  sha256_test.cpp
  diagnostic_test.cpp
  case_loader_test.cpp
  case_validation_test.cpp)
target_link_libraries(hub_case_tests PRIVATE swashplate_case GTest::gtest_main swashplate_warnings)

include(GoogleTest)
gtest_discover_tests(hub_case_tests)
