# Unsteady vortex-lattice aerodynamics: Biot-Savart kernels (scalar reference and AVX2/FMA),
# vortex-ring lifting surfaces, free or prescribed wake, Kutta-Joukowski station loads.
# Pure computation: no DDS, no protobuf, nothing from hub/ or adapters/.
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_library(swashplate_vlm STATIC
  biot_savart.cpp
  biot_savart_simd.cpp
  hover_relaxation.cpp
  rotor_wake_defaults.cpp
  surface.cpp
  tree_evaluator.cpp
  uvlm_solver.cpp
  vtk_output.cpp)
target_include_directories(swashplate_vlm PUBLIC ${SWASHPLATE_SOURCE_DIR})
# Eigen types appear in the public headers, so consumers need Eigen too.
target_link_libraries(swashplate_vlm PUBLIC Eigen3::Eigen PRIVATE swashplate_warnings OpenMP::OpenMP_CXX)
# Only the SIMD kernel is built for x86-64-v3 (AVX2 + FMA); biot_savart.cpp checks the CPU at run
# time before calling it. It includes no Eigen: Eigen's alignment changes with -mavx, and Eigen
# types must not cross between translation units built for different targets.
set_source_files_properties(biot_savart_simd.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3")

add_executable(vlm_bench bench/vlm_bench.cpp bench/peak_kernels.cpp)
target_link_libraries(vlm_bench PRIVATE swashplate_vlm swashplate_warnings OpenMP::OpenMP_CXX)
# Only the peak micro kernels need AVX2/FMA; the rest of the benchmark shares Eigen types with the
# library and must be built for the same target (Eigen alignment depends on -mavx).
set_source_files_properties(bench/peak_kernels.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3")

add_subdirectory(tests)
