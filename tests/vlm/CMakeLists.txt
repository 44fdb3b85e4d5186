# Vortex-lattice aero server over loopback DDS: the real `swashplate` binary runs cases/vlm_hover.case
# (prescribed-rotor player + model "vlm") on DDS domains 120..126, one per test; vlm_server_test.cpp
# drives the server in process (no DDS): its checkpoint/restore, relaxed start and default wake.
add_executable(vlm_server_tests vlm_run_test.cpp vlm_server_test.cpp)
target_compile_definitions(vlm_server_tests PRIVATE SWASHPLATE_SOURCE_ROOT="${SWASHPLATE_SOURCE_DIR}")
target_link_libraries(vlm_server_tests PRIVATE swashplate_test_support swashplate_adapters GTest::gtest_main
  swashplate_warnings)

add_test(NAME vlm_server_checkpoint COMMAND vlm_server_tests --gtest_filter=VlmServer.*)
set_tests_properties(vlm_server_checkpoint PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME vlm_server_default_wake COMMAND vlm_server_tests --gtest_filter=VlmServerDefaultWake.*)
set_tests_properties(vlm_server_default_wake PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME vlm_server_relaxed_start COMMAND vlm_server_tests --gtest_filter=VlmServerRelaxed.*)
set_tests_properties(vlm_server_relaxed_start PROPERTIES LABELS unit TIMEOUT 120)

add_test(NAME vlm_hover_dds_ct COMMAND vlm_server_tests --gtest_filter=VlmValidation.*)
set_tests_properties(vlm_hover_dds_ct PROPERTIES LABELS "validation;integration" TIMEOUT 60)
add_test(NAME vlm_hover_free_wake_landgrebe COMMAND vlm_server_tests --gtest_filter=VlmFreeWakeValidation.*)
set_tests_properties(vlm_hover_free_wake_landgrebe PROPERTIES LABELS "validation;integration" TIMEOUT 300)
add_test(NAME vlm_server_bad_input_dds COMMAND vlm_server_tests --gtest_filter=VlmBadInput.*)
set_tests_properties(vlm_server_bad_input_dds PROPERTIES LABELS integration TIMEOUT 60)
add_test(NAME vlm_server_tree_dds COMMAND vlm_server_tests --gtest_filter=VlmTree.*)
set_tests_properties(vlm_server_tree_dds PROPERTIES LABELS integration TIMEOUT 90)
