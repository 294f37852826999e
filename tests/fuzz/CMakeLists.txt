# Fuzzing of every parser of outside input (README.md here). One source per target, each defining
# LLVMFuzzerTestOneInput:
#   path_csv        io::read_path on the raw bytes
#   trajectory_csv  io::read_trajectory (first byte: which built-in model)
#   urdf            model::load_urdf (first bytes: import options)
#   model_json      convert::model_from_json -> model_from_proto, validated and shared (needs the service)
#   requests        Plan/Track/PutRobot request bytes -> server::prepare_* (needs the service)
#
# Any compiler: slithers_fuzz_replay_<target> = the target + a plain main (replay_main.cpp) that
# feeds it files; ctest fuzz.replay.<target> (label fuzz) replays the committed seeds, the
# generated seeds and regressions/<target>/ (every crash ever found).
# SLITHERS_BUILD_FUZZERS=ON with clang (preset fuzz): also slithers_fuzz_<target>, libFuzzer
# binaries, with the project libraries instrumented for coverage, ASan and UBSan; the custom target
# slithers_fuzzers builds them all and the seeds. scripts/fuzz.sh runs them.

set(SLITHERS_FUZZ_TARGETS path_csv trajectory_csv urdf)
if(TARGET slithers_convert)
  list(APPEND SLITHERS_FUZZ_TARGETS model_json)
endif()
if(TARGET slithers_server_lib)
  list(APPEND SLITHERS_FUZZ_TARGETS requests)
endif()

set(SLITHERS_FUZZ_ENABLED OFF)
if(SLITHERS_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(SLITHERS_FUZZ_ENABLED ON)
  else()
    message(WARNING "SLITHERS_BUILD_FUZZERS needs clang (got ${CMAKE_CXX_COMPILER_ID}): only the replay "
                    "drivers are built; use the preset fuzz (scripts/install-deps.sh fuzz)")
  endif()
endif()

if(SLITHERS_FUZZ_ENABLED)
  # The code under test gets coverage instrumentation (no libFuzzer main) and the sanitizers;
  # every executable linking it gets the sanitizer runtimes. UB is a failure (no recovery).
  set(SLITHERS_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  foreach(lib slithers_core slithers_proto slithers_convert slithers_server_lib)
    if(TARGET ${lib})
      target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${SLITHERS_FUZZ_SANITIZERS})
      target_link_options(${lib} INTERFACE -fsanitize=address,undefined)
    endif()
  endforeach()
endif()

# Seeds: make_seeds writes valid inputs of every target (from the built-in models and the path
# generators) into the build tree at build time; committed hand-written ones are in seeds/.
# URDF seeds: the reference files in tests/data/urdf and the small ones in urdf/, behind option prefixes.
set(SLITHERS_FUZZ_SEED_DIR ${CMAKE_CURRENT_BINARY_DIR}/seeds)
file(GLOB SLITHERS_FUZZ_URDF_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/urdf/*.urdf
     ${CMAKE_CURRENT_SOURCE_DIR}/urdf/*.urdf)
add_executable(slithers_fuzz_make_seeds make_seeds.cpp)
target_link_libraries(slithers_fuzz_make_seeds PRIVATE slithers::core)
if(TARGET slithers_convert)
  target_link_libraries(slithers_fuzz_make_seeds PRIVATE slithers_convert)
  target_compile_definitions(slithers_fuzz_make_seeds PRIVATE SLITHERS_FUZZ_HAVE_CONVERT=1)
endif()
slithers_enable_warnings(slithers_fuzz_make_seeds)
add_custom_command(
  OUTPUT ${SLITHERS_FUZZ_SEED_DIR}/stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${SLITHERS_FUZZ_SEED_DIR}
  COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
          $<TARGET_FILE:slithers_fuzz_make_seeds> ${SLITHERS_FUZZ_SEED_DIR} ${SLITHERS_FUZZ_URDF_FILES}
  COMMAND ${CMAKE_COMMAND} -E touch ${SLITHERS_FUZZ_SEED_DIR}/stamp
  DEPENDS slithers_fuzz_make_seeds ${SLITHERS_FUZZ_URDF_FILES}
  COMMENT "fuzz seeds -> ${SLITHERS_FUZZ_SEED_DIR}"
  VERBATIM)
add_custom_target(slithers_fuzz_seeds ALL DEPENDS ${SLITHERS_FUZZ_SEED_DIR}/stamp)

function(slithers_fuzz_link target name)
  target_link_libraries(${target} PRIVATE slithers::core spdlog::spdlog)
  if(name STREQUAL "model_json")
    target_link_libraries(${target} PRIVATE slithers_convert slithers_proto)
  elseif(name STREQUAL "requests")
    target_link_libraries(${target} PRIVATE slithers_server_lib slithers_convert slithers_proto)
  endif()
  slithers_enable_warnings(${target})
endfunction()

if(SLITHERS_FUZZ_ENABLED)
  add_custom_target(slithers_fuzzers)
  add_dependencies(slithers_fuzzers slithers_fuzz_seeds)
endif()

foreach(name IN LISTS SLITHERS_FUZZ_TARGETS)
  # The replay driver: plain main, any compiler; part of the normal test suite.
  add_executable(slithers_fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
  slithers_fuzz_link(slithers_fuzz_replay_${name} ${name})
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name} ${SLITHERS_FUZZ_SEED_DIR}/${name}
             ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  add_test(NAME fuzz.replay.${name} COMMAND slithers_fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS fuzz TIMEOUT 300)

  if(SLITHERS_FUZZ_ENABLED)
    add_executable(slithers_fuzz_${name} fuzz_${name}.cpp)
    slithers_fuzz_link(slithers_fuzz_${name} ${name})
    target_compile_options(slithers_fuzz_${name} PRIVATE -fsanitize=fuzzer ${SLITHERS_FUZZ_SANITIZERS})
    target_link_options(slithers_fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    add_dependencies(slithers_fuzzers slithers_fuzz_${name})
  endif()
endforeach()
# The seeds are written at build time; the replay tests need them.
foreach(name IN LISTS SLITHERS_FUZZ_TARGETS)
  add_dependencies(slithers_fuzz_replay_${name} slithers_fuzz_seeds)
endforeach()

# The exact outcome of each bug the fuzzers found (normal test builds only).
if(TARGET GTest::gtest_main)
  add_executable(fuzz_regression_tests regression_test.cpp)
  target_link_libraries(fuzz_regression_tests PRIVATE slithers::core GTest::gtest_main)
  slithers_enable_warnings(fuzz_regression_tests)
  gtest_discover_tests(fuzz_regression_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fuzz TIMEOUT 60)
endif()
