# client/: everything that calls the service.
#   include/, src/  slithers_client: the thin C++ client library (one class, slithers::client::Client).
#                   Its public header speaks core types only; the generated stubs and the
#                   conversion layer stay PRIVATE.
#   cli/            slithers_cli: the `slithers` command-line client. run.cpp builds the app and
#                   dispatches; each subcommand is a cmd_<name>.cpp that registers its own flags;
#                   context.* (global flags, connecting), plan_flags.* (flags of plan and
#                   plan-batch), cli_common.* (exit codes, errors, list parsers, files) are shared.
#                   slithers_cli_lib holds all of it but main(), for the tests.
#   report/         slithers_report: the self-contained HTML report of a plan.
#   python/         the Python package `slithers` (not built by CMake; tests/python).

# The HTML report module.
add_subdirectory(report)

find_package(fmt REQUIRED)

add_library(slithers_client src/client.cpp)
add_library(slithers::client ALIAS slithers_client)
target_include_directories(slithers_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slithers_client
  PUBLIC slithers::core
  PRIVATE slithers_convert slithers_proto fmt::fmt)
set_target_properties(slithers_client PROPERTIES POSITION_INDEPENDENT_CODE ON)
slithers_enable_warnings(slithers_client)

find_package(CLI11 CONFIG REQUIRED)

# The CLI's commands as a library, so that tests can link the helpers (parsers, progress).
add_library(slithers_cli_lib STATIC
  cli/cli_common.cpp
  cli/context.cpp
  cli/json_syntax.cpp
  cli/plan_flags.cpp
  cli/plan_output.cpp
  cli/progress.cpp
  cli/robot_models.cpp
  cli/run.cpp
  cli/cmd_robots.cpp
  cli/cmd_robot_show.cpp
  cli/cmd_robot_put.cpp
  cli/cmd_robot_delete.cpp
  cli/cmd_robot_import.cpp
  cli/cmd_plan.cpp
  cli/cmd_plan_batch.cpp
  cli/cmd_report.cpp
  cli/cmd_health.cpp)
target_include_directories(slithers_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(slithers_cli_lib
  PUBLIC slithers::client slithers::core CLI11::CLI11
  PRIVATE slithers_convert slithers_proto slithers_report fmt::fmt)
slithers_enable_warnings(slithers_cli_lib)

add_executable(slithers_cli cli/main.cpp)
set_target_properties(slithers_cli PROPERTIES OUTPUT_NAME slithers)
target_link_libraries(slithers_cli PRIVATE slithers_cli_lib)
slithers_enable_warnings(slithers_cli)
install(TARGETS slithers_cli RUNTIME DESTINATION bin)
