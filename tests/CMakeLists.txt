find_package(GTest REQUIRED)
include(GoogleTest)

# Small helpers shared by every test binary (pose comparison, seeded randomness).
add_library(slithers_test_support INTERFACE)
target_include_directories(slithers_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(slithers_test_support INTERFACE
  SLITHERS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

file(GLOB SLITHERS_TEST_DIRS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS SLITHERS_TEST_DIRS)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The repository is self-contained: nothing refers to a path outside the checkout.
add_test(NAME SelfContained COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-self-contained.sh ${PROJECT_SOURCE_DIR})
