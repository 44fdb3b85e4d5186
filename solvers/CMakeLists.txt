# solvers/: pure computation. No DDS, no protobuf (DESIGN.md section 2).
add_subdirectory(state)
add_subdirectory(testphysics)
add_subdirectory(structure)
add_subdirectory(aero/strip)
add_subdirectory(aero/vlm)
add_subdirectory(control)
