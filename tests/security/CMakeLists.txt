# Security tests: TLS and mutual TLS, bearer-token authorisation, model-name validation over gRPC,
# and the CLI's TLS/token options end to end. Certificates are generated in the test with the
# openssl command (package openssl); none are committed.
if(NOT TARGET slithers_client OR NOT TARGET slithers_server_lib OR NOT TARGET slithers-server
   OR NOT TARGET slithers_client_test_support)
  return()
endif()
find_program(SLITHERS_OPENSSL_EXECUTABLE openssl)
if(NOT SLITHERS_OPENSSL_EXECUTABLE)
  message(WARNING "openssl not found: the TLS tests will be skipped (scripts/install-deps.sh test)")
  set(SLITHERS_OPENSSL_EXECUTABLE "")
endif()

add_executable(security_tests
  security_support.cpp
  auth_test.cpp
  cli_security_test.cpp
  model_name_test.cpp
  tls_test.cpp
  token_file_test.cpp)
target_link_libraries(security_tests PRIVATE
  slithers::client slithers_server_lib slithers_convert slithers_proto slithers::core
  slithers_client_test_support slithers_test_support spdlog::spdlog GTest::gtest_main)
target_compile_definitions(security_tests PRIVATE SLITHERS_OPENSSL_BIN="${SLITHERS_OPENSSL_EXECUTABLE}")
add_dependencies(security_tests slithers_cli slithers-server)
slithers_enable_warnings(security_tests)
gtest_discover_tests(security_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180 LABELS security)
