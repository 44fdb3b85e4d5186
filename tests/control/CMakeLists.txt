# The "library" controller server over real processes (loopback DDS, domains 180..189, one per
# run): the example C controller against the built-in PD, broken libraries, sensor faults.
add_executable(control_library_tests control_library_test.cpp)
target_compile_definitions(control_library_tests PRIVATE
  SWASHPLATE_EXAMPLE_CONTROLLER="$<TARGET_FILE:swashplate_example_controller>"
  SWASHPLATE_WRONG_ABI_CONTROLLER="$<TARGET_FILE:swashplate_broken_controller_wrong_abi>"
  SWASHPLATE_MISSING_STEP_CONTROLLER="$<TARGET_FILE:swashplate_broken_controller_missing_step>"
  SWASHPLATE_NAN_CONTROLLER="$<TARGET_FILE:swashplate_broken_controller_nan>")
target_link_libraries(control_library_tests PRIVATE swashplate_test_support GTest::gtest_main swashplate_warnings)
# The libraries are loaded at run time, never linked: build them with the test.
add_dependencies(control_library_tests swashplate_example_controller swashplate_broken_controller_wrong_abi
  swashplate_broken_controller_missing_step swashplate_broken_controller_nan)

add_test(NAME control_library_matches_builtin_pd_dds
  COMMAND control_library_tests --gtest_filter=ControlLibraryValidation.*)
set_tests_properties(control_library_matches_builtin_pd_dds PROPERTIES LABELS "validation;integration" TIMEOUT 60)
add_test(NAME control_library_bad_library_dds COMMAND control_library_tests --gtest_filter=ControlLibraryBad.*)
set_tests_properties(control_library_bad_library_dds PROPERTIES LABELS integration TIMEOUT 60)
add_test(NAME control_library_sensor_faults_dds COMMAND control_library_tests --gtest_filter=ControlLibraryFaults.*)
set_tests_properties(control_library_sensor_faults_dds PROPERTIES LABELS integration TIMEOUT 60)
