# Unit tests (Validation* excluded) are discovered one ctest entry per test; the analytic validation
# against the monolithic solution is registered separately as hub_* tests labelled `validation`, so
# `ctest -L validation` runs exactly the physics acceptance checks.
add_executable(testphysics_tests split_oscillator_test.cpp split_oscillator_validation_test.cpp)
target_link_libraries(testphysics_tests PRIVATE swashplate_testphysics GTest::gtest_main swashplate_warnings)

include(GoogleTest)
gtest_discover_tests(testphysics_tests TEST_FILTER "-Validation*")

add_test(NAME hub_split_oscillator_convergence
         COMMAND testphysics_tests --gtest_filter=ValidationConvergence.*)
add_test(NAME hub_split_oscillator_energy
         COMMAND testphysics_tests --gtest_filter=ValidationEnergy.*)
set_tests_properties(hub_split_oscillator_convergence hub_split_oscillator_energy
                     PROPERTIES LABELS validation TIMEOUT 30)
