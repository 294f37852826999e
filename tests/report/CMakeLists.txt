# Tests of the HTML report (client/report): SVG pieces, the page, and a real headless-Chromium check.
# The report needs no gRPC: if client/ did not add it (e.g. SLITHERS_BUILD_SERVICE=OFF), add it here.
if(NOT TARGET slithers_report)
  add_subdirectory(${PROJECT_SOURCE_DIR}/client/report ${CMAKE_BINARY_DIR}/client/report)
endif()

add_executable(report_tests svg_test.cpp report_test.cpp)
target_link_libraries(report_tests PRIVATE slithers::report slithers_test_support GTest::gtest_main)
slithers_enable_warnings(report_tests)
gtest_discover_tests(report_tests DISCOVERY_TIMEOUT 60)

# The browser test: renders the vertical-helix report in headless Chromium. Fails when chromium is
# not installed (scripts/install-deps.sh browser installs it).
find_program(SLITHERS_CHROMIUM NAMES chromium chromium-browser google-chrome DOC "Browser for the report test")
add_executable(report_browser_test browser_test.cpp)
target_link_libraries(report_browser_test PRIVATE slithers::report slithers_test_support GTest::gtest)
target_compile_definitions(report_browser_test PRIVATE
  SLITHERS_CHROMIUM="${SLITHERS_CHROMIUM}" SLITHERS_REPORT_ARTIFACTS="${CMAKE_CURRENT_BINARY_DIR}/artifacts")
slithers_enable_warnings(report_browser_test)
add_test(NAME ReportBrowser.VerticalHelix COMMAND report_browser_test)
set_tests_properties(ReportBrowser.VerticalHelix PROPERTIES TIMEOUT 300 LABELS browser)
