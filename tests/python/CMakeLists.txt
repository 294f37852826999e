# The Python client package (client/python, import name `slithers`): pytest against real
# slithers-server processes, the C++ CLI for the bit-for-bit CSV comparison, openssl for the TLS
# certificates. Debian's python3-pytest, -grpcio, -protobuf, -numpy, -matplotlib, -venv, -pip
# (scripts/install-deps.sh test). A missing tool or module fails these tests; none skips.
if(NOT TARGET slithers-server OR NOT TARGET slithers_cli)
  return()
endif()

# Debian's interpreter, which has the python3-* packages (a pyenv or venv python3 on PATH may not).
find_program(SLITHERS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SLITHERS_PYTHON3)
  find_program(SLITHERS_PYTHON3 NAMES python3)
endif()
find_program(SLITHERS_PYTHON_OPENSSL openssl)

set(py_tests client cli_compare security package)
foreach(name IN LISTS py_tests)
  set(test_name PythonClient-${name})
  if(SLITHERS_PYTHON3 AND SLITHERS_PYTHON_OPENSSL)
    add_test(NAME ${test_name}
             COMMAND ${SLITHERS_PYTHON3} -m pytest -p no:cacheprovider -v -rA
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(${test_name} PROPERTIES
      ENVIRONMENT "SLITHERS_SERVER_BIN=$<TARGET_FILE:slithers-server>;SLITHERS_CLI_BIN=$<TARGET_FILE:slithers_cli>;SLITHERS_OPENSSL=${SLITHERS_PYTHON_OPENSSL};SLITHERS_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
  else()
    # Fails visibly rather than skipping: python3 and openssl are in scripts/install-deps.sh.
    add_test(NAME ${test_name}
             COMMAND ${CMAKE_COMMAND} -E echo "python3 or openssl not found (scripts/install-deps.sh test)")
    set_tests_properties(${test_name} PROPERTIES WILL_FAIL ON)
  endif()
  set_tests_properties(${test_name} PROPERTIES TIMEOUT 900 LABELS "python;client")
endforeach()
