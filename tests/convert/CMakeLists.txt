# Unit tests of slithers_convert without a server: the status mapping in both directions, the
# protocol constants and StepResult's reason fields (the other conversions are exercised over the
# wire in tests/integration/).
if(NOT TARGET slithers_convert)
  return()
endif()
file(GLOB SLITHERS_CONVERT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(convert_tests ${SLITHERS_CONVERT_TESTS})
target_link_libraries(convert_tests PRIVATE slithers::convert slithers_test_support GTest::gtest_main)
slithers_enable_warnings(convert_tests)
gtest_discover_tests(convert_tests DISCOVERY_TIMEOUT 60)
