# adapters/: binds solvers to the protocol through the participant runtime, and the CLI.
add_library(swashplate_adapters STATIC models.cpp testphysics/oscillator_servers.cpp aero/strip_server.cpp
  kinematics/prescribed_rotor.cpp control/pd_controller.cpp aero/case_aero_inputs.cpp
  state_file.cpp)
target_include_directories(swashplate_adapters PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_adapters PUBLIC swashplate_runtime swashplate_case swashplate_testphysics swashplate_state_blob swashplate_strip
  PRIVATE swashplate_warnings)
target_sources(swashplate_adapters PRIVATE aero/vlm_server.cpp)  # model "vlm"
target_link_libraries(swashplate_adapters PUBLIC swashplate_vlm)
target_sources(swashplate_adapters PRIVATE control/library_controller.cpp)  # model "library"
# Controller servers on the solvers/control laws (models "governor", "autopilot", "ibc", "hhc") and what they share.
target_sources(swashplate_adapters PRIVATE control/channels.cpp control/sampled_controller.cpp control/governor_server.cpp
  control/autopilot_server.cpp control/ibc_server.cpp control/hhc_server.cpp)
target_link_libraries(swashplate_adapters PRIVATE swashplate_control ${CMAKE_DL_LIBS})
add_subdirectory(control/examples)
# model "multibody": solvers/structure as the structure server
target_sources(swashplate_adapters PRIVATE structure/multibody_model.cpp structure/multibody_server.cpp
  structure/markers.cpp structure/structural_analysis.cpp)
target_link_libraries(swashplate_adapters PUBLIC swashplate_structure)

add_executable(swashplate cli/main.cpp cli/analyze.cpp)
target_link_libraries(swashplate PRIVATE swashplate_adapters swashplate_launcher swashplate_orchestrator CLI11::CLI11
  swashplate_warnings)
add_subdirectory(control/tests)

# Strip-theory benchmark (own main, not a test): `scripts/bench aero-strip`, see bench/strip_bench.cpp.
add_executable(strip_bench aero/bench/strip_bench.cpp)
target_link_libraries(strip_bench PRIVATE swashplate_adapters swashplate_warnings)

# The shipped BO105 structure as the server runs it (own main, not a test): `scripts/bench structure`,
# see structure/bench/shipped_bench.cpp.
add_executable(structure_shipped_bench structure/bench/shipped_bench.cpp)
target_link_libraries(structure_shipped_bench PRIVATE swashplate_adapters swashplate_warnings)
target_compile_definitions(structure_shipped_bench PRIVATE SWASHPLATE_SOURCE_DIR_STRING="${SWASHPLATE_SOURCE_DIR}")
