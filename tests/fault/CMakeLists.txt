# Fault tests (gtest): misbehaving clients against an in-process server, kill -9 of a
# slithers-server subprocess during PutRobot storms, full disk / read-only / unwritable model
# directories (mount namespaces, setpriv), and the model repository's own name and mode rules.
# (slithers-load is defined in tests/load, configured after this directory: referenced by name only.)
if(NOT TARGET slithers_server_lib OR NOT TARGET slithers-server)
  return()
endif()
find_package(gRPC CONFIG REQUIRED)

add_executable(fault_tests
  fault_support.cpp
  client_faults_test.cpp
  crash_test.cpp
  disk_test.cpp
  hardening_test.cpp
  repository_test.cpp
  ${PROJECT_SOURCE_DIR}/tests/integration/service_test_support.cpp)
target_include_directories(fault_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/integration)
target_link_libraries(fault_tests PRIVATE
  slithers_server_lib slithers_convert slithers_proto slithers::core slithers_test_support
  gRPC::grpc++ spdlog::spdlog GTest::gtest_main)
target_compile_definitions(fault_tests PRIVATE
  SLITHERS_SERVER_BIN="$<TARGET_FILE:slithers-server>"
  SLITHERS_LOAD_BIN="$<TARGET_FILE:slithers-load>")
add_dependencies(fault_tests slithers-server slithers-load)
slithers_enable_warnings(fault_tests)
gtest_discover_tests(fault_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180 LABELS fault)
