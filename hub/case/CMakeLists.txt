# Case files: text-format parsing with located errors, semantic validation, defaults, hashing.
add_library(swashplate_case STATIC
  sha256.cpp
  diagnostic.cpp
  field_locator.cpp
  case_loader.cpp
  case_validation.cpp
  case_files.cpp)
target_include_directories(swashplate_case PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_case PUBLIC swashplate_case_proto PRIVATE swashplate_warnings)

add_subdirectory(tests)
