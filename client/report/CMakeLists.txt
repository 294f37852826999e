# slithers_report: the self-contained HTML report of a plan (inline SVG figures, Table I metrics,
# planner settings). Links only slithers_core: no gRPC, no Protobuf, no plotting stack.
# The page: report.cpp assembles it (entry points), page_data.cpp checks the input and lays out the
# columns, figures.cpp and tables.cpp draw the sections (shared in src/page.hpp). The plots (svg.hpp):
# svg.cpp text formats and the figure, svg_axes.cpp ticks, scales and axes, svg_marks.cpp lines,
# markers and the legend (shared in src/svg_detail.hpp).
add_library(slithers_report
  src/report.cpp
  src/page_data.cpp
  src/figures.cpp
  src/tables.cpp
  src/svg.cpp
  src/svg_axes.cpp
  src/svg_marks.cpp)
add_library(slithers::report ALIAS slithers_report)
target_include_directories(slithers_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slithers_report PUBLIC slithers::core)
set_target_properties(slithers_report PROPERTIES POSITION_INDEPENDENT_CODE ON)
slithers_enable_warnings(slithers_report)

# slithers-report-demo: plans a built-in path with the core planner (or reads a trajectory CSV)
# and writes the report; used by docs/make-screenshots.sh and the browser test.
add_executable(slithers-report-demo tools/report_demo.cpp)
target_link_libraries(slithers-report-demo PRIVATE slithers::report)
slithers_enable_warnings(slithers-report-demo)
