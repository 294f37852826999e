#pragma once
/// @file server.hpp
/// The SLITHERS gRPC server: slithers.v1.PlannerService (callback API), grpc.health.v1.Health
/// and server reflection, hosting the models of a ModelRepository.
///
/// This header shows no gRPC or Protobuf type. Inside server/src each call has its file:
/// admission.* (what every call goes through: token check, draining, slots, the calls shutdown
/// stops), plan_call.*, track_call.*, model_calls.* (the unary model calls) and server.cpp
/// (start-up and shutdown). Requests are checked in requests.hpp; statuses are mapped in
/// slithers/convert/status.hpp.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "slithers/core/result.hpp"
#include "slithers/server/config.hpp"
#include "slithers/server/model_repository.hpp"

namespace slithers::server {

/// Health service name of the planner (the overall status "" follows it).
inline constexpr const char* kHealthServiceName = "slithers.v1.PlannerService";

class Server {
 public:
  /// Opens the model repository, binds the listen address and starts serving (health SERVING).
  /// UNAVAILABLE if the address cannot be bound; a bad config as validate(); TLS and token file
  /// errors as make_server_credentials / Authorizer::create; repository errors as ModelRepository::open.
  static Result<std::unique_ptr<Server>> start(const ServerConfig& config);
  ~Server();  ///< shutdown(0 s) if still running
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// The bound port (the real one when the config asked for port 0).
  int port() const;
  const ServerConfig& config() const;
  ModelRepository& models();

  /// Graceful stop: health NOT_SERVING, new calls refused with UNAVAILABLE, in-flight Plan/Track
  /// calls get up to `grace` to finish, then they are stopped (a Plan ends UNAVAILABLE; a Track
  /// session is cancelled, the client sees CANCELLED) and the server shuts down. Idempotent and
  /// thread-safe; returns when the server has stopped.
  void shutdown(std::chrono::milliseconds grace);
  void shutdown();  ///< with config().grace_seconds
  bool shutting_down() const;

  /// Plan and Track calls in progress.
  int active_calls() const;
  /// Steps solved by every Plan and Track call since start (to observe that work stops).
  std::uint64_t steps_solved() const;
  /// Waits until no Plan/Track call is in progress or `timeout` passed; true if idle.
  bool wait_idle(std::chrono::milliseconds timeout) const;

  struct Impl;

 private:
  explicit Server(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slithers::server
