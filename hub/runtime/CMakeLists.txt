# Participant runtime: the one server life cycle shared by every role, and signal handling.
add_library(swashplate_runtime STATIC node.cpp participant_runtime.cpp signals.cpp)
target_include_directories(swashplate_runtime PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_runtime PUBLIC swashplate_protocol swashplate_case_proto swashplate_schema
  spdlog::spdlog Threads::Threads PRIVATE swashplate_warnings)
