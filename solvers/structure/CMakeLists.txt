# STRUCTURE: geometrically exact multibody structural solver (rotations, beams, sparse Newton).
# Pure computation: no DDS, no protobuf, nothing from hub/ or adapters/.

# SuiteSparse ships no CMake config on Debian (5.12): locate KLU/UMFPACK and their dependencies.
find_path(SWASHPLATE_SUITESPARSE_INCLUDE_DIR NAMES klu.h umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
# Consumers include <suitesparse/klu.h>, so the include dir we add is the parent of suitesparse/.
get_filename_component(SWASHPLATE_SUITESPARSE_PARENT_DIR ${SWASHPLATE_SUITESPARSE_INCLUDE_DIR} DIRECTORY)
foreach(lib klu umfpack amd colamd btf suitesparseconfig)
  string(TOUPPER ${lib} LIBU)
  find_library(SWASHPLATE_${LIBU}_LIBRARY NAMES ${lib} REQUIRED)
endforeach()

add_library(swashplate_structure STATIC
  rotation.cpp
  sparse_solver.cpp
  beam_element.cpp
  structural_model.cpp
  structural_model_joints.cpp
  structural_model_energy.cpp
  discrete_gradient.cpp
  joint_library.cpp
  static_solver.cpp
  modal_analysis.cpp
  linearization.cpp
  steady_rotation.cpp
  fan_plot.cpp
  floquet.cpp
  inertia.cpp
  dynamic_solver.cpp
  distributed_load.cpp
  checkpoint_state.cpp)
target_include_directories(swashplate_structure PUBLIC ${SWASHPLATE_SOURCE_DIR})
# The Newton step's hot files at -O3 whatever the build type (RelWithDebInfo is -O2): GCC then inlines
# the fixed-size Eigen products of the beam residual; 1.14x on the seven-element rotor bench
# (docs/PERFORMANCE.md, structure, session 4). No -march: Eigen's alignment must match across files.
set_source_files_properties(rotation.cpp beam_element.cpp inertia.cpp structural_model.cpp dynamic_solver.cpp
  PROPERTIES COMPILE_OPTIONS "-O3")
# SuiteSparse headers stay private: only sparse_solver.cpp includes them.
target_include_directories(swashplate_structure SYSTEM PRIVATE ${SWASHPLATE_SUITESPARSE_PARENT_DIR})
target_link_libraries(swashplate_structure
  PUBLIC Eigen3::Eigen
  PRIVATE swashplate_warnings
          ${SWASHPLATE_KLU_LIBRARY} ${SWASHPLATE_UMFPACK_LIBRARY} ${SWASHPLATE_AMD_LIBRARY}
          ${SWASHPLATE_COLAMD_LIBRARY} ${SWASHPLATE_BTF_LIBRARY} ${SWASHPLATE_SUITESPARSECONFIG_LIBRARY})

add_subdirectory(tests)

# Reference-blade benchmark (own main, not a test): see bench/structure_bench.cpp.
add_executable(structure_bench bench/structure_bench.cpp)
target_link_libraries(structure_bench PRIVATE swashplate_structure swashplate_warnings)

# Fan plot of the rotating uniform cantilever as CSV (example program; see bench/fan_plot_cantilever.cpp).
add_executable(structure_fan_plot bench/fan_plot_cantilever.cpp)
target_link_libraries(structure_fan_plot PRIVATE swashplate_structure swashplate_warnings)
