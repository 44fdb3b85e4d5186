# hub/: transport and orchestration. Knows no physics (DESIGN.md section 2).
add_subdirectory(case)
add_subdirectory(protocol)
add_subdirectory(transport)
add_subdirectory(runtime)
add_subdirectory(orchestrator)
add_subdirectory(launcher)
