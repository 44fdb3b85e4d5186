# Example user controller (C, shared library, the ABI of ../swashplate_controller.h) and broken
# variants the tests load to check the server's refusals.
add_library(swashplate_example_controller SHARED pd_controller.c)
target_include_directories(swashplate_example_controller PRIVATE ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_example_controller PRIVATE swashplate_warnings)

foreach(variant wrong_abi missing_step nan)
  string(TOUPPER ${variant} upper)
  add_library(swashplate_broken_controller_${variant} SHARED broken_controller.c)
  target_include_directories(swashplate_broken_controller_${variant} PRIVATE ${SWASHPLATE_SOURCE_DIR})
  target_compile_definitions(swashplate_broken_controller_${variant} PRIVATE SWASHPLATE_BROKEN_${upper})
  target_link_libraries(swashplate_broken_controller_${variant} PRIVATE swashplate_warnings)
endforeach()
