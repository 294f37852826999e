find_package(GTest REQUIRED)
include(GoogleTest)

# Small helpers shared by every test binary (pose comparison, seeded randomness).
add_library(slithers_test_support INTERFACE)
target_include_directories(slithers_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(slithers_test_support INTERFACE
  SLITHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# security after client (it links client's test support). data/, golden/, support/, tools/ and tsan/
# hold files, not targets.
foreach(dir bench bench_service client convert core deploy fault fuzz integration load python report security urdf)
  add_subdirectory(${dir})
endforeach()

# The repository is self-contained: nothing refers to a path outside the checkout.
add_test(NAME SelfContained COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-self-contained.sh ${PROJECT_SOURCE_DIR})

# slithers-paper's --lookahead flag (tools/paper): errors and what a run states.
add_test(NAME PaperLookahead COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/paper_lookahead.sh $<TARGET_FILE:slithers-paper>)
set_tests_properties(PaperLookahead PROPERTIES TIMEOUT 300 LABELS tools)
