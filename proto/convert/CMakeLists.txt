# slithers_convert: what the server and the client share about the wire. Links both slithers_core
# and slithers_proto (core itself never sees Protobuf or gRPC).
#   convert.hpp proto <-> core conversion, checking message shape and naming the field;
#               src/: convert.cpp (names, enums, geometry), model_convert.cpp (models, URDF
#               options, JSON), plan_convert.cpp (options, states, paths), result_convert.cpp
#               (steps, metrics); fields.hpp holds their private helpers
#   status.*    core Error <-> grpc::Status, both directions (the one code mapping)
#   protocol.*  metadata keys and the bearer-token rule
find_package(fmt REQUIRED)

add_library(slithers_convert
  src/convert.cpp
  src/model_convert.cpp
  src/plan_convert.cpp
  src/result_convert.cpp
  src/protocol.cpp
  src/status.cpp)
add_library(slithers::convert ALIAS slithers_convert)
target_include_directories(slithers_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slithers_convert PUBLIC slithers_core slithers_proto gRPC::grpc++ PRIVATE fmt::fmt)
set_target_properties(slithers_convert PROPERTIES POSITION_INDEPENDENT_CODE ON)
slithers_enable_warnings(slithers_convert)
