add_executable(transport_tests transport_test.cpp)
target_link_libraries(transport_tests PRIVATE swashplate_protocol GTest::gtest_main Threads::Threads swashplate_warnings)
include(GoogleTest)
gtest_discover_tests(transport_tests PROPERTIES TIMEOUT 60)

# Nothing leaks: the whole transport suite under valgrind; definite leaks or memory errors fail it.
find_program(VALGRIND valgrind)
if(VALGRIND)
  add_test(NAME hub_transport_leaks
           COMMAND ${VALGRIND} --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite
                   --show-leak-kinds=definite $<TARGET_FILE:transport_tests>)
  set_tests_properties(hub_transport_leaks PROPERTIES TIMEOUT 300 LABELS memcheck)
endif()
