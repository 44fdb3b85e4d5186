# Strip-theory (blade element) aerodynamics: airfoil tables, section loads (quasi-steady and
# Wagner indicial), inflow models (momentum, Drees, Pitt-Peters), rotor performance.
# Pure computation: no DDS, no protobuf, nothing from hub/ or adapters/.
add_library(swashplate_strip STATIC
  airfoil_table.cpp
  section.cpp
  inflow.cpp
  strip_surface.cpp
  strip_state.cpp
  rotor.cpp)
target_include_directories(swashplate_strip PUBLIC ${SWASHPLATE_SOURCE_DIR})
# Eigen types appear in the public headers, so consumers need Eigen too.
target_link_libraries(swashplate_strip PUBLIC Eigen3::Eigen swashplate_state_blob PRIVATE swashplate_warnings)

add_subdirectory(tests)
