# Multibody structure server. multibody_server_test.cpp drives the server in process (no DDS:
# markers, load map, stations vs the prescribed rotor, model checks); joint_library_server_test.cpp
# the joint library and force elements through the case schema; rotor_cases_test.cpp the shipped BO105-like
# rotor's rotating frequencies and the articulated rotor's swashplate kinematics; multibody_checkpoint_test.cpp the
# server's checkpoint/restore (bit for bit) and the case's distributed loads; multibody_run_test.cpp runs the
# real `swashplate` binary over loopback DDS on domains 190..199 and 113 (one per test).
add_executable(structure_server_tests multibody_server_test.cpp multibody_run_test.cpp joint_library_server_test.cpp
  rotor_cases_test.cpp multibody_checkpoint_test.cpp)
target_compile_definitions(structure_server_tests PRIVATE SWASHPLATE_SOURCE_ROOT="${SWASHPLATE_SOURCE_DIR}")
target_link_libraries(structure_server_tests PRIVATE swashplate_test_support swashplate_adapters GTest::gtest_main
  swashplate_warnings)

add_test(NAME structure_server_unit COMMAND structure_server_tests --gtest_filter=Multibody*:-MultibodyDynamics.*)
set_tests_properties(structure_server_unit PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME structure_stiff_rotor_strip_hover_dds COMMAND structure_server_tests --gtest_filter=StructureValidation.*)
set_tests_properties(structure_stiff_rotor_strip_hover_dds PROPERTIES LABELS "validation;integration" TIMEOUT 180)
add_test(NAME structure_server_bad_input_dds COMMAND structure_server_tests --gtest_filter=StructureBadInput.*)
set_tests_properties(structure_server_bad_input_dds PROPERTIES LABELS integration TIMEOUT 60)
add_test(NAME structure_server_rotating_flap_frequency COMMAND structure_server_tests --gtest_filter=MultibodyDynamics.*)
set_tests_properties(structure_server_rotating_flap_frequency PROPERTIES LABELS validation TIMEOUT 120)
add_test(NAME structure_bo105_rotating_frequencies COMMAND structure_server_tests --gtest_filter=BO105Validation.*)
set_tests_properties(structure_bo105_rotating_frequencies PROPERTIES LABELS validation TIMEOUT 120)
add_test(NAME structure_bo105_hover_dds COMMAND structure_server_tests --gtest_filter=StructureBo105.*)
set_tests_properties(structure_bo105_hover_dds PROPERTIES LABELS "validation;integration" TIMEOUT 180)
add_test(NAME structure_articulated_swashplate COMMAND structure_server_tests --gtest_filter=ArticulatedValidation.*)
set_tests_properties(structure_articulated_swashplate PROPERTIES LABELS validation TIMEOUT 120)
# `swashplate analyze` (standalone structural analyses, no DDS): the real binary on the shipped analysis cases
# (scripts/gen_analysis_cases.py) against closed forms, and its bad-input messages.
add_executable(structure_analyze_tests analyze_test.cpp)
target_compile_definitions(structure_analyze_tests PRIVATE SWASHPLATE_SOURCE_ROOT="${SWASHPLATE_SOURCE_DIR}")
target_link_libraries(structure_analyze_tests PRIVATE swashplate_test_support GTest::gtest_main swashplate_warnings)
foreach(_t IN ITEMS CantileverModes CantileverBuckling CantileverStatic RotatingBarSteady RotatingBeamFanPlot HingedBladeFloquet HingedBladeModes
    Bo105FanPlot)
  string(REGEX REPLACE "([a-z0-9])([A-Z])" "\\1_\\2" _n ${_t})
  string(TOLOWER ${_n} _n)
  add_test(NAME structure_analyze_${_n} COMMAND structure_analyze_tests --gtest_filter=AnalyzeValidation.${_t})
  set_tests_properties(structure_analyze_${_n} PROPERTIES LABELS validation TIMEOUT 60)
endforeach()
add_test(NAME structure_analyze_bad_input COMMAND structure_analyze_tests --gtest_filter=AnalyzeBadInput.*)
set_tests_properties(structure_analyze_bad_input PROPERTIES LABELS unit TIMEOUT 60)
