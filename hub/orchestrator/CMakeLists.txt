# Orchestrator: run configuration, coupling schemes, pacing, output folder, recording and replay.
add_library(swashplate_orchestrator STATIC orchestrator.cpp run_outputs.cpp recording.cpp pacing.cpp run_control.cpp
  ctl_client.cpp)
target_include_directories(swashplate_orchestrator PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_orchestrator PUBLIC swashplate_runtime PRIVATE swashplate_warnings)

add_subdirectory(tests)

# The cost of the run-control hook per step (`scripts/bench ctl`).
add_executable(run_control_bench bench/run_control_bench.cpp)
target_link_libraries(run_control_bench PRIVATE swashplate_orchestrator swashplate_warnings)
