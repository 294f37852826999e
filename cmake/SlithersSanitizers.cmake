# Sanitizer builds (presets asan and tsan), per target instead of a global add_compile_options:
#   SLITHERS_SANITIZE  ASan + UBSan, no recovery from UB
#   SLITHERS_TSAN      ThreadSanitizer
# slithers_apply_sanitizers(), called once at the end of the top-level CMakeLists.txt, instruments
# every target this project builds (libraries, executables, tests), including the generated
# slithers_proto: its messages are built and read on the server's and gRPC's threads, and TSan
# sees only the accesses of instrumented code. What the project does not build is not
# instrumented: Debian's gRPC, Protobuf, Abseil, GoogleTest, NLopt and the C++ runtime; a TSan
# report that lies inside them is suppressed, entry by entry, in tests/tsan/tsan.supp. The libFuzzer
# build (tests/fuzz) chooses its own instrumentation.

# The targets defined in dir and, recursively, in its subdirectories.
function(_slithers_targets_below dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub IN LISTS subdirs)
    _slithers_targets_below(${sub} sub_targets)
    list(APPEND targets ${sub_targets})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(slithers_apply_sanitizers)
  if(SLITHERS_SANITIZE AND SLITHERS_TSAN)
    message(FATAL_ERROR "SLITHERS_SANITIZE (ASan) and SLITHERS_TSAN cannot be combined")
  elseif(SLITHERS_SANITIZE)
    set(compile_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    set(link_flags -fsanitize=address,undefined)
  elseif(SLITHERS_TSAN)
    set(compile_flags -fsanitize=thread -fno-omit-frame-pointer)
    set(link_flags -fsanitize=thread)
  else()
    return()
  endif()
  _slithers_targets_below(${PROJECT_SOURCE_DIR} targets)
  if(SLITHERS_TSAN)
    # The orderings gRPC guarantees, made visible to TSan (tests/tsan/grpc_happens_before.cpp).
    add_library(slithers_tsan_grpc OBJECT ${PROJECT_SOURCE_DIR}/tests/tsan/grpc_happens_before.cpp)
    target_compile_options(slithers_tsan_grpc PRIVATE ${compile_flags})
    slithers_enable_warnings(slithers_tsan_grpc)
  endif()
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(STATIC|OBJECT)_LIBRARY$")
      target_compile_options(${target} PRIVATE ${compile_flags})
    elseif(type MATCHES "^(EXECUTABLE|SHARED_LIBRARY|MODULE_LIBRARY)$")
      target_compile_options(${target} PRIVATE ${compile_flags})
      target_link_options(${target} PRIVATE ${link_flags})
      if(SLITHERS_TSAN AND type STREQUAL "EXECUTABLE")
        target_link_libraries(${target} PRIVATE slithers_tsan_grpc)
      endif()
    endif()
    # INTERFACE libraries and custom targets compile nothing.
  endforeach()
endfunction()
