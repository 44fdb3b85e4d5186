# Unit tests are discovered one ctest entry per test (Validation* suites excluded); the physics
# acceptance checks are registered separately as structure_* tests labelled `validation`.
add_executable(structure_tests
  rotation_test.cpp
  sparse_solver_test.cpp
  beam_element_test.cpp
  static_solver_test.cpp
  validation_test.cpp
  joint_library_test.cpp
  dynamics_test.cpp
  analyses_test.cpp
  energy_scheme_test.cpp
  distributed_load_test.cpp)
target_link_libraries(structure_tests PRIVATE swashplate_structure GTest::gtest_main swashplate_warnings)

include(GoogleTest)
gtest_discover_tests(structure_tests TEST_FILTER "-Validation*")

add_test(NAME structure_rollup COMMAND structure_tests --gtest_filter=ValidationRollup.*)
add_test(NAME structure_cantilever_tip COMMAND structure_tests --gtest_filter=ValidationCantilever.*)
add_test(NAME structure_cantilever_modes COMMAND structure_tests --gtest_filter=ValidationModal.*)
add_test(NAME structure_rotating_cantilever COMMAND structure_tests --gtest_filter=ValidationRotating.*)
add_test(NAME structure_dynamic_period COMMAND structure_tests --gtest_filter=ValidationDynamicPeriod.*)
add_test(NAME structure_dynamic_energy COMMAND structure_tests --gtest_filter=ValidationDynamicEnergy.*)
add_test(NAME structure_joint_drift COMMAND structure_tests --gtest_filter=ValidationJointDrift.*)
add_test(NAME structure_flap_hinge COMMAND structure_tests --gtest_filter=ValidationFlapHinge.*)
add_test(NAME structure_buckling COMMAND structure_tests --gtest_filter=ValidationBuckling.*)
add_test(NAME structure_four_bar COMMAND structure_tests --gtest_filter=ValidationFourBar.*)
add_test(NAME structure_backlash_stop COMMAND structure_tests --gtest_filter=ValidationBacklashStop.*)
add_test(NAME structure_gyroscopic_modes COMMAND structure_tests --gtest_filter=ValidationGyroscopicModes.*)
add_test(NAME structure_hinged_modes COMMAND structure_tests --gtest_filter=ValidationHingedModes.*)
add_test(NAME structure_damped_modes COMMAND structure_tests --gtest_filter=ValidationDampedModes.*)
add_test(NAME structure_fan_plot COMMAND structure_tests --gtest_filter=ValidationFanPlot.*)
add_test(NAME structure_floquet COMMAND structure_tests --gtest_filter=ValidationFloquet.*)
add_test(NAME structure_flying_spaghetti COMMAND structure_tests --gtest_filter=ValidationFlyingSpaghetti.*)
add_test(NAME structure_distributed_uniform COMMAND structure_tests --gtest_filter=ValidationDistributedUniform.*)
add_test(NAME structure_distributed_triangular COMMAND structure_tests --gtest_filter=ValidationDistributedTriangular.*)
add_test(NAME structure_distributed_ring COMMAND structure_tests --gtest_filter=ValidationDistributedRing.*)
add_test(NAME structure_distributed_moment COMMAND structure_tests --gtest_filter=ValidationDistributedMoment.*)
add_test(NAME structure_distributed_follower COMMAND structure_tests --gtest_filter=ValidationDistributedFollower.*)
set_tests_properties(structure_rollup structure_cantilever_tip structure_cantilever_modes
                     structure_rotating_cantilever structure_dynamic_period structure_dynamic_energy
                     structure_joint_drift structure_flap_hinge structure_buckling structure_four_bar
                     structure_backlash_stop structure_gyroscopic_modes structure_hinged_modes
                     structure_damped_modes structure_fan_plot structure_floquet
                     structure_flying_spaghetti structure_distributed_uniform structure_distributed_triangular
                     structure_distributed_ring structure_distributed_moment structure_distributed_follower PROPERTIES LABELS validation TIMEOUT 60)
