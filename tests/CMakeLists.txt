# Integration tests start the real `swashplate` binary as separate processes on loopback; each
# test uses its own DDS domain so tests running at the same time never see each other.
add_library(swashplate_test_support STATIC support/run_support.cpp)
target_include_directories(swashplate_test_support PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_compile_definitions(swashplate_test_support PRIVATE SWASHPLATE_BINARY="$<TARGET_FILE:swashplate>")
target_link_libraries(swashplate_test_support PUBLIC swashplate_launcher GTest::gtest fmt::fmt PRIVATE swashplate_warnings)
add_dependencies(swashplate_test_support swashplate)

add_executable(integration_tests integration/oscillator_run_test.cpp integration/run_failures_test.cpp
  integration/control_loop_test.cpp integration/ctl_test.cpp)
target_link_libraries(integration_tests PRIVATE swashplate_test_support swashplate_testphysics GTest::gtest_main
  Eigen3::Eigen swashplate_warnings)

include(GoogleTest)
gtest_discover_tests(integration_tests TEST_FILTER "-*Validation*" PROPERTIES LABELS integration TIMEOUT 120)
add_test(NAME hub_split_oscillator_dds_convergence COMMAND integration_tests --gtest_filter=OscillatorValidation.*)
set_tests_properties(hub_split_oscillator_dds_convergence PROPERTIES LABELS "validation;integration" TIMEOUT 300)
add_test(NAME control_pd_closed_loop_dds COMMAND integration_tests --gtest_filter=ControlLoopValidation.*)
set_tests_properties(control_pd_closed_loop_dds PROPERTIES LABELS "validation;integration" TIMEOUT 120)

# Two hosts in network namespaces with the LAN profile, clean and with packet loss (needs root).
add_test(NAME hub_multihost_two_hosts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/multihost/two_hosts.sh $<TARGET_FILE:swashplate>)
set_tests_properties(hub_multihost_two_hosts PROPERTIES LABELS "integration;multihost" SKIP_RETURN_CODE 77 TIMEOUT 120)
add_subdirectory(strip)
add_subdirectory(vlm)
add_subdirectory(control)
add_subdirectory(structure)

# Every shipped case passes `swashplate check` (a schema or validation change must update them).
file(GLOB _shipped_cases CONFIGURE_DEPENDS ${SWASHPLATE_SOURCE_DIR}/cases/*.case)
foreach(_case IN LISTS _shipped_cases)
  get_filename_component(_name ${_case} NAME_WE)
  add_test(NAME hub_case_valid_${_name} COMMAND $<TARGET_FILE:swashplate> check ${_case})
  set_tests_properties(hub_case_valid_${_name} PROPERTIES LABELS integration TIMEOUT 30)
endforeach()
