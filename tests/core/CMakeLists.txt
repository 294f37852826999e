file(GLOB SLITHERS_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(core_tests ${SLITHERS_CORE_TESTS})
target_link_libraries(core_tests PRIVATE slithers::core slithers_test_support GTest::gtest_main)
slithers_enable_warnings(core_tests)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)
# lookahead_test.cpp checks the private horizon solver (core/src/horizon_solver.hpp) against a
# dense NLopt formulation of the same problem.
target_include_directories(core_tests PRIVATE ${CMAKE_SOURCE_DIR}/core/src)
target_link_libraries(core_tests PRIVATE PkgConfig::NLOPT)
