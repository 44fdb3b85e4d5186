# Thin C++ layer over the Cyclone DDS C API: RAII owners, typed readers/writers, typed errors, QoS profiles.
file(READ ${SWASHPLATE_SOURCE_DIR}/deploy/cyclonedds/loopback.xml LOOPBACK_XML)
file(READ ${SWASHPLATE_SOURCE_DIR}/deploy/cyclonedds/lan.xml LAN_XML)
configure_file(profiles.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/hub/transport/profiles.hpp @ONLY)

add_library(swashplate_transport STATIC dds_error.cpp qos.cpp domain.cpp matching.cpp waitset.cpp)
target_include_directories(swashplate_transport PUBLIC ${SWASHPLATE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(swashplate_transport PUBLIC CycloneDDS::ddsc fmt::fmt PRIVATE swashplate_warnings)

add_subdirectory(tests)
