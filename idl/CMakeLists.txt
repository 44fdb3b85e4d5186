# Data plane types (idlc -> C) and the case schema (protoc -> C++).
# idlc_generate makes an INTERFACE library whose sources would compile into every consumer; compile
# them once here instead, without our warning flags (the code is generated).
idlc_generate(TARGET swashplate_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/swashplate.idl)
add_library(swashplate_idl STATIC)
target_link_libraries(swashplate_idl PRIVATE swashplate_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(swashplate_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})

add_library(swashplate_case_proto STATIC)
protobuf_generate(TARGET swashplate_case_proto LANGUAGE cpp
  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/case.proto
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(swashplate_case_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(swashplate_case_proto PUBLIC protobuf::libprotobuf)

# The schema hash identifies the wire format: the IDL and the case schema together. A server
# whose hash differs from the orchestrator's is refused by name.
file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/swashplate.idl _idl_hash)
file(SHA256 ${CMAKE_CURRENT_SOURCE_DIR}/case.proto _proto_hash)
string(SHA256 SWASHPLATE_SCHEMA_HASH "${_idl_hash}${_proto_hash}")
string(SUBSTRING ${SWASHPLATE_SCHEMA_HASH} 0 16 SWASHPLATE_SCHEMA_HASH)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS swashplate.idl case.proto)
configure_file(schema_hash.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/swashplate/schema_hash.hpp @ONLY)
add_library(swashplate_schema INTERFACE)
target_include_directories(swashplate_schema INTERFACE ${CMAKE_CURRENT_BINARY_DIR})
