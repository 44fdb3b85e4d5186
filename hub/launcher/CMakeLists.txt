# Launcher: child processes of `swashplate run`.
add_library(swashplate_launcher STATIC child_process.cpp launcher.cpp)
target_include_directories(swashplate_launcher PUBLIC ${SWASHPLATE_SOURCE_DIR})
target_link_libraries(swashplate_launcher PUBLIC swashplate_orchestrator PRIVATE swashplate_warnings)
