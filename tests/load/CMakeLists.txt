# slithers-load: the load tool (N clients streaming Plan calls; throughput, per-step latency,
# failures by status, server memory), and LoadTest: 64 clients for SLITHERS_LOAD_SECONDS against a
# slithers-server subprocess; passes when no call failed and the server's RSS stayed flat after
# warm-up (never on speed). scripts/soak.sh runs the same for longer.
if(NOT TARGET slithers_proto OR NOT TARGET slithers-server)
  return()
endif()

find_package(gRPC CONFIG REQUIRED)

add_executable(slithers-load slithers_load.cpp)
target_link_libraries(slithers-load PRIVATE slithers_proto gRPC::grpc++)
slithers_enable_warnings(slithers-load)

set(SLITHERS_LOAD_SECONDS 120 CACHE STRING "Duration of the LoadTest ctest (s); the issue asks for 120")
set(SLITHERS_LOAD_CLIENTS 64 CACHE STRING "Concurrent clients of the LoadTest ctest")

# Warm-up: a quarter of the run, at most 60 s (the server's RSS settles within ~30 s at 64 clients).
math(EXPR _load_warmup "${SLITHERS_LOAD_SECONDS} / 4")
if(_load_warmup GREATER 60)
  set(_load_warmup 60)
endif()
math(EXPR _load_timeout "${SLITHERS_LOAD_SECONDS} + 180")
# Exactly one slot per client: back-to-back calls at the limit must never be refused (a call frees
# its slot before its status reaches the client), so any RESOURCE_EXHAUSTED fails the test.
set(_load_plans ${SLITHERS_LOAD_CLIENTS})

add_test(NAME LoadTest
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_load.sh
    --server $<TARGET_FILE:slithers-server> --load $<TARGET_FILE:slithers-load>
    --max-concurrent-plans ${_load_plans} --
    --clients ${SLITHERS_LOAD_CLIENTS} --duration ${SLITHERS_LOAD_SECONDS} --warmup ${_load_warmup}
    --json ${CMAKE_CURRENT_BINARY_DIR}/load_test.json --progress 30)
set_tests_properties(LoadTest PROPERTIES LABELS load TIMEOUT ${_load_timeout} RUN_SERIAL TRUE)

# The tool's own command line: bad flags name the flag and exit 64, --help exits 0.
add_test(NAME LoadToolRejectsBadFlags
  COMMAND $<TARGET_FILE:slithers-load> --target 127.0.0.1:1 --clients 0 --duration 1)
set_tests_properties(LoadToolRejectsBadFlags PROPERTIES LABELS load TIMEOUT 30
  PASS_REGULAR_EXPRESSION "--clients: expected an integer in 1..4096")
add_test(NAME LoadToolHelp COMMAND $<TARGET_FILE:slithers-load> --help)
set_tests_properties(LoadToolHelp PROPERTIES LABELS load TIMEOUT 30 PASS_REGULAR_EXPRESSION "usage: slithers-load")
