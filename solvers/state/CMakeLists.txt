# Versioned byte blobs of solver state (checkpoints, implicit-coupling restores), shared by every
# solver's server. Pure computation: no DDS, no protobuf.
add_library(swashplate_state_blob STATIC state_blob.cpp)
target_include_directories(swashplate_state_blob PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_state_blob PRIVATE swashplate_warnings)
