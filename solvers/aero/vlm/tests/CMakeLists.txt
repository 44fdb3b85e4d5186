# Unit tests (Validation* suites excluded) are discovered one ctest entry per test; each physics
# validation against an analytic or published value is a vlm_* ctest labelled `validation`.
add_executable(vlm_tests
  biot_savart_test.cpp
  hover_test.cpp
  solver_test.cpp
  tree_test.cpp
  validation_test.cpp
  vtk_output_test.cpp)
target_link_libraries(vlm_tests PRIVATE swashplate_vlm GTest::gtest_main swashplate_warnings)

include(GoogleTest)
gtest_discover_tests(vlm_tests TEST_FILTER "-Validation*" TEST_PREFIX "vlm." DISCOVERY_TIMEOUT 30)

set(_vlm_validation
  vlm_kernel:ValidationKernel
  vlm_rectangular_lift_slope:ValidationRectangularWing
  vlm_elliptic_wing:ValidationEllipticWing
  vlm_wagner:ValidationWagner
  vlm_tree_error:ValidationTreeError
  vlm_hover_momentum:ValidationHoverMomentum
  vlm_free_wake_hover:ValidationFreeWakeHover)
foreach(_entry IN LISTS _vlm_validation)
  string(REPLACE ":" ";" _pair "${_entry}")
  list(GET _pair 0 _name)
  list(GET _pair 1 _suite)
  add_test(NAME ${_name} COMMAND vlm_tests --gtest_filter=${_suite}.*)
  set_tests_properties(${_name} PROPERTIES LABELS validation TIMEOUT 60)
endforeach()
