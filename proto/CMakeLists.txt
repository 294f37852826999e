# slithers_proto: the generated Protobuf + gRPC code of proto/slithers/v1/*.proto (no warning
# flags: generated code is not ours). slithers_convert (convert/): proto <-> core conversion (message
# shape; core checks values), the status mapping and the protocol constants, shared by the server
# and the client.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

if(TARGET gRPC::grpc_cpp_plugin)
  set(SLITHERS_GRPC_CPP_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
else()
  find_program(SLITHERS_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
endif()

set(SLITHERS_PROTO_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(SLITHERS_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(SLITHERS_PROTO_FILES slithers/v1/planner.proto grpc/health/v1/health.proto)

set(SLITHERS_PROTO_SOURCES)
set(SLITHERS_PROTO_HEADERS)
foreach(proto IN LISTS SLITHERS_PROTO_FILES)
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(out
    ${SLITHERS_PROTO_OUT}/${stem}.pb.cc ${SLITHERS_PROTO_OUT}/${stem}.pb.h
    ${SLITHERS_PROTO_OUT}/${stem}.grpc.pb.cc ${SLITHERS_PROTO_OUT}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SLITHERS_PROTO_OUT}
    COMMAND protobuf::protoc
            --proto_path=${SLITHERS_PROTO_ROOT}
            --cpp_out=${SLITHERS_PROTO_OUT}
            --grpc_out=${SLITHERS_PROTO_OUT}
            --plugin=protoc-gen-grpc=${SLITHERS_GRPC_CPP_PLUGIN}
            ${SLITHERS_PROTO_ROOT}/${proto}
    DEPENDS ${SLITHERS_PROTO_ROOT}/${proto} protobuf::protoc
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND SLITHERS_PROTO_SOURCES ${SLITHERS_PROTO_OUT}/${stem}.pb.cc ${SLITHERS_PROTO_OUT}/${stem}.grpc.pb.cc)
  list(APPEND SLITHERS_PROTO_HEADERS ${SLITHERS_PROTO_OUT}/${stem}.pb.h ${SLITHERS_PROTO_OUT}/${stem}.grpc.pb.h)
endforeach()

add_library(slithers_proto ${SLITHERS_PROTO_SOURCES} ${SLITHERS_PROTO_HEADERS})
add_library(slithers::proto ALIAS slithers_proto)
# SYSTEM: warnings of generated headers do not reach the targets that include them.
target_include_directories(slithers_proto SYSTEM PUBLIC ${SLITHERS_PROTO_OUT})
target_link_libraries(slithers_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set_target_properties(slithers_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The .proto files, for tools that want them (e.g. grpcurl -import-path).
set(SLITHERS_PROTO_DIR ${SLITHERS_PROTO_ROOT} CACHE INTERNAL "Directory of the .proto files")

add_subdirectory(convert)
