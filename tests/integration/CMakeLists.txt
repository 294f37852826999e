# Loopback integration tests of slithers-server: a real server in-process on 127.0.0.1:0, talked
# to through the raw generated stubs (the client library has its own tests in tests/client/).
if(NOT TARGET slithers_server_lib)
  return()
endif()
add_executable(service_integration_tests
  service_test_support.cpp
  plan_test.cpp
  errors_test.cpp
  lifecycle_test.cpp
  process_test.cpp
  limits_test.cpp
  repository_test.cpp
  track_test.cpp
  contract_test.cpp)
target_link_libraries(service_integration_tests PRIVATE
  slithers_server_lib slithers_convert slithers_proto slithers::core slithers_test_support
  spdlog::spdlog GTest::gtest_main)
target_compile_definitions(service_integration_tests PRIVATE SLITHERS_SERVER_BINARY="$<TARGET_FILE:slithers-server>")
add_dependencies(service_integration_tests slithers-server)
slithers_enable_warnings(service_integration_tests)
gtest_discover_tests(service_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS integration)
