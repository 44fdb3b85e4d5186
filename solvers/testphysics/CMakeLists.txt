# TEST PHYSICS: the split oscillator that proves the hub before any rotor physics exists.
# Pure computation: no DDS, no protobuf.
add_library(swashplate_testphysics STATIC split_oscillator.cpp)
target_include_directories(swashplate_testphysics PUBLIC ${SWASHPLATE_SOURCE_DIR})
# Eigen is used once, in MonolithicOscillator's constructor; it stays out of the public header.
target_link_libraries(swashplate_testphysics PRIVATE Eigen3::Eigen swashplate_warnings)

add_subdirectory(tests)
