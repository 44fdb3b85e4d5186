# solvers/: pure computation. No DDS, no protobuf.
add_subdirectory(testphysics)
