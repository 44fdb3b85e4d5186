cmake_minimum_required(VERSION 3.25)
project(swashplate VERSION 0.1.0 LANGUAGES C CXX)

# Default build type: optimized with debug info, so benchmarks and backtraces are both meaningful.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SWASHPLATE_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(SWASHPLATE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

# Warnings apply to our own targets only (generated code is compiled separately, see idl/).
add_library(swashplate_warnings INTERFACE)
target_compile_options(swashplate_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<COMPILE_LANGUAGE:CXX>:-Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual>)
if(SWASHPLATE_WERROR)
  target_compile_options(swashplate_warnings INTERFACE -Werror)
endif()
if(SWASHPLATE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(CycloneDDS REQUIRED)
find_package(Protobuf REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

set(SWASHPLATE_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

enable_testing()

add_subdirectory(idl)
add_subdirectory(hub)
add_subdirectory(solvers)
add_subdirectory(adapters)
add_subdirectory(tests)
