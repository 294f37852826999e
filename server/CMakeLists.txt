# slithers_server_lib: the gRPC service, the model repository and the configuration;
# slithers-server: a thin main() around it. One source per job (server/src):
#   admission.cpp         what every call goes through: token check, draining, slots, shutdown
#   plan_call.cpp         Plan
#   track_call.cpp        Track
#   model_calls.cpp       ListRobots, GetRobot, PutRobot, DeleteRobot
#   requests.cpp          the checks of the requests
#   model_repository.cpp  the hosted models
#   config.cpp            flags and environment
#   security.cpp          TLS and tokens
#   logging.cpp           log lines and the crash report
#   server.cpp            start-up: builder, limits, interceptors, Server's lifecycle
find_package(gRPC CONFIG REQUIRED)
find_package(fmt REQUIRED)
# The command line of config.cpp.
find_package(CLI11 CONFIG REQUIRED)
# TLS file checks in security.cpp (libssl-dev, a dependency of libgrpc-dev).
find_package(OpenSSL REQUIRED)

add_library(slithers_server_lib
  src/admission.cpp
  src/config.cpp
  src/logging.cpp
  src/model_calls.cpp
  src/model_repository.cpp
  src/plan_call.cpp
  src/requests.cpp
  src/security.cpp
  src/server.cpp
  src/track_call.cpp)
add_library(slithers::server ALIAS slithers_server_lib)
target_include_directories(slithers_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(slithers_server_lib
  PUBLIC slithers_core slithers_convert slithers_proto gRPC::grpc++
  PRIVATE gRPC::grpc++_reflection fmt::fmt spdlog::spdlog OpenSSL::SSL OpenSSL::Crypto CLI11::CLI11)
slithers_enable_warnings(slithers_server_lib)

add_executable(slithers-server src/main.cpp)
target_link_libraries(slithers-server PRIVATE slithers_server_lib spdlog::spdlog)
slithers_enable_warnings(slithers-server)
install(TARGETS slithers-server RUNTIME DESTINATION bin)
