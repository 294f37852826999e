# Tests of the client library and the `slithers` CLI against a real server: in-process
# (slithers_server_lib on 127.0.0.1:0) for the library and CLI tests, three slithers-server
# subprocesses for the replica test.
if(NOT TARGET slithers_client OR NOT TARGET slithers_server_lib OR NOT TARGET slithers-server)
  return()
endif()

add_library(slithers_client_test_support STATIC process.cpp)
target_include_directories(slithers_client_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(slithers_client_test_support PUBLIC
  SLITHERS_CLI_BIN="$<TARGET_FILE:slithers_cli>"
  SLITHERS_SERVER_BIN="$<TARGET_FILE:slithers-server>")
target_link_libraries(slithers_client_test_support PUBLIC slithers_test_support GTest::gtest)
slithers_enable_warnings(slithers_client_test_support)

# The CLI's helpers alone (no server).
add_executable(cli_unit_tests cli_unit_test.cpp)
target_link_libraries(cli_unit_tests PRIVATE slithers_cli_lib GTest::gtest_main)
slithers_enable_warnings(cli_unit_tests)
gtest_discover_tests(cli_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS client)

foreach(t client cli replica)
  add_executable(${t}_tests ${t}_test.cpp)
  target_link_libraries(${t}_tests PRIVATE
    slithers::client slithers_server_lib slithers_convert slithers::core
    slithers_client_test_support slithers_test_support GTest::gtest_main)
  # The subprocess tests run the binaries: build them first.
  add_dependencies(${t}_tests slithers_cli slithers-server)
  slithers_enable_warnings(${t}_tests)
  gtest_discover_tests(${t}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS client)
endforeach()
