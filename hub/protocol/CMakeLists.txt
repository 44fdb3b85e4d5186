# Protocol: topic table, value types, codecs and tagged inboxes over the transport.
add_library(swashplate_protocol STATIC codec.cpp run_control.cpp)
target_include_directories(swashplate_protocol PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_protocol PUBLIC swashplate_transport swashplate_idl PRIVATE swashplate_warnings)
