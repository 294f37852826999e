// Start-up and shutdown of slithers-server: the gRPC builder with its limits and interceptors,
// the service that hands each call to its file (plan_call, track_call, model_calls), health and
// reflection, and Server's lifecycle.
#include "slithers/server/server.hpp"

#include <fmt/format.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <mutex>
#include <utility>
#include <vector>

#include "admission.hpp"
#include "model_calls.hpp"
#include "plan_call.hpp"
#include "slithers/convert/protocol.hpp"
#include "slithers/server/security.hpp"
#include "slithers/v1/planner.grpc.pb.h"
#include "track_call.hpp"

namespace slithers::server {
namespace {

/// slithers.v1.PlannerService: each RPC entry point hands the call to its own file.
class PlannerServiceImpl final : public v1::PlannerService::CallbackService {
 public:
  explicit PlannerServiceImpl(Shared& shared) : shared_(shared) {}

  grpc::ServerUnaryReactor* ListRobots(grpc::CallbackServerContext* ctx, const v1::ListRobotsRequest*,
                                       v1::ListRobotsResponse* resp) override {
    return list_robots(shared_, ctx, resp);
  }
  grpc::ServerUnaryReactor* GetRobot(grpc::CallbackServerContext* ctx, const v1::GetRobotRequest* req,
                                     v1::GetRobotResponse* resp) override {
    return get_robot(shared_, ctx, *req, resp);
  }
  grpc::ServerUnaryReactor* PutRobot(grpc::CallbackServerContext* ctx, const v1::PutRobotRequest* req,
                                     v1::PutRobotResponse* resp) override {
    return put_robot(shared_, ctx, *req, resp);
  }
  grpc::ServerUnaryReactor* DeleteRobot(grpc::CallbackServerContext* ctx, const v1::DeleteRobotRequest* req,
                                        v1::DeleteRobotResponse*) override {
    return delete_robot(shared_, ctx, *req);
  }
  grpc::ServerWriteReactor<v1::PlanResponse>* Plan(grpc::CallbackServerContext* ctx,
                                                   const v1::PlanRequest* req) override {
    return plan_call(shared_, ctx, req);
  }
  grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* Track(grpc::CallbackServerContext* ctx) override {
    return track_call(shared_, ctx);
  }

 private:
  Shared& shared_;
};

int to_ms(double seconds) { return static_cast<int>(std::lround(seconds * 1000.0)); }

/// Keepalive and connection management as channel arguments (validate() bounds the values).
void apply_limits(const ServerConfig& c, grpc::ServerBuilder& builder) {
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, to_ms(c.keepalive_time_seconds));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, to_ms(c.keepalive_timeout_seconds));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             to_ms(c.keepalive_min_client_interval_seconds));
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 2);
  if (c.max_connection_idle_seconds > 0.0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, to_ms(c.max_connection_idle_seconds));
  }
  if (c.max_connection_age_seconds > 0.0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, to_ms(c.max_connection_age_seconds));
    if (c.max_connection_age_grace_seconds > 0.0) {
      builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS, to_ms(c.max_connection_age_grace_seconds));
    }
  }
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, c.max_streams_per_connection);
  // gRPC sets SO_REUSEPORT by default on Linux: a second server on a port in use would start and
  // share it. Off, binding fails and start-up says so.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
}

/// Adds the replica id to the initial metadata of the calls whose handlers are not ours (the
/// built-in grpc.health.v1 service and reflection); slithers.v1 calls add it themselves
/// (begin_call).
class ReplicaMetadataInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit ReplicaMetadataInterceptor(const std::string& replica_id) : replica_id_(replica_id) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      auto* md = methods->GetSendInitialMetadata();
      if (md != nullptr && md->find(convert::kReplicaMetadataKey) == md->end()) {
        md->emplace(convert::kReplicaMetadataKey, replica_id_);
      }
    }
    methods->Proceed();
  }

 private:
  const std::string& replica_id_;  // Shared::config outlives every call
};

class ReplicaMetadataInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit ReplicaMetadataInterceptorFactory(const std::string& replica_id) : replica_id_(replica_id) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(grpc::experimental::ServerRpcInfo* info) override {
    const std::string_view method = info->method() != nullptr ? info->method() : "";
    if (method.rfind("/slithers.v1.", 0) == 0) return nullptr;
    return new ReplicaMetadataInterceptor(replica_id_);
  }

 private:
  const std::string& replica_id_;
};

spdlog::level::level_enum parse_level(const std::string& s) {
  if (s == "warning") return spdlog::level::warn;
  return spdlog::level::from_str(s);
}

/// The config the server runs with: `config` with the replica id defaulted to the host name.
ServerConfig effective_config(ServerConfig config) {
  if (config.replica_id.empty()) config.replica_id = host_name();
  return config;
}

}  // namespace

struct Server::Impl {
  explicit Impl(ServerConfig config) : shared(std::move(config)) {}

  Shared shared;
  std::unique_ptr<PlannerServiceImpl> service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  std::mutex shutdown_mu;
  bool stopped = false;
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { shutdown(std::chrono::milliseconds(0)); }

Result<std::unique_ptr<Server>> Server::start(const ServerConfig& config) {
  if (auto s = validate(config); !s) return s.error();
  auto impl = std::make_unique<Impl>(effective_config(config));
  Shared& shared = impl->shared;
  spdlog::set_level(parse_level(config.log_level));
  // Security (security.hpp): TLS files and tokens are read here, once.
  auto credentials = make_server_credentials(config);
  if (!credentials) return std::move(credentials).error();
  auto auth = Authorizer::create(config);
  if (!auth) return std::move(auth).error();
  shared.auth = std::move(auth).value();
  RepositoryLimits limits;
  limits.max_model_bytes = config.max_model_bytes;
  limits.max_models = static_cast<std::size_t>(config.max_models);
  limits.max_repository_bytes = config.max_repository_bytes;
  auto repo = ModelRepository::open(config.model_dir, limits);
  if (!repo) return std::move(repo).error();
  shared.repo = std::move(repo).value();
  if (config.model_dir.empty()) {
    spdlog::warn("no model repository directory (--model-dir): hosted models live in memory only");
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  impl->service = std::make_unique<PlannerServiceImpl>(shared);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.listen, *credentials, &impl->port);
  builder.RegisterService(impl->service.get());
  builder.SetMaxReceiveMessageSize(config.max_message_bytes);
  builder.SetMaxSendMessageSize(config.max_message_bytes);
  apply_limits(config, builder);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<ReplicaMetadataInterceptorFactory>(shared.config.replica_id));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  impl->server = builder.BuildAndStart();
  if (!impl->server || impl->port == 0) {
    const auto colon = config.listen.rfind(':');
    return Error{Code::kUnavailable,
                 fmt::format("--listen: cannot listen on '{}' (port {}): the port is in use (another "
                             "slithers-server still running?), not permitted, or the address is not local",
                             config.listen, colon == std::string::npos ? config.listen : config.listen.substr(colon + 1))};
  }
  shared.admission.start_watchdog();
  auto* health = impl->server->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus(kHealthServiceName, true);
  spdlog::info("slithers-server listening on {} (port {}), replica {}, {} models hosted, model dir '{}' ({})",
               config.listen, impl->port, shared.config.replica_id, shared.repo->list().size(), config.model_dir,
               transport_description(config));
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

int Server::port() const { return impl_->port; }
const ServerConfig& Server::config() const { return impl_->shared.config; }
ModelRepository& Server::models() { return *impl_->shared.repo; }
bool Server::shutting_down() const { return impl_->shared.admission.draining(); }
int Server::active_calls() const { return impl_->shared.admission.active(); }
std::uint64_t Server::steps_solved() const { return impl_->shared.steps_total.load(); }

bool Server::wait_idle(std::chrono::milliseconds timeout) const { return impl_->shared.admission.wait_idle(timeout); }

void Server::shutdown() {
  shutdown(std::chrono::milliseconds(static_cast<long long>(impl_->shared.config.grace_seconds * 1000.0)));
}

void Server::shutdown(std::chrono::milliseconds grace) {
  std::lock_guard guard(impl_->shutdown_mu);
  if (impl_->stopped) return;
  Admission& admission = impl_->shared.admission;
  admission.start_draining();
  auto* health = impl_->server->GetHealthCheckService();
  health->SetServingStatus(kHealthServiceName, false);
  health->SetServingStatus(false);
  spdlog::info("shutting down: health NOT_SERVING, refusing new calls, {} in flight, grace {} ms", admission.active(),
               grace.count());
  admission.stop_calls(grace);
  // Cancels whatever is left after one more second.
  impl_->server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  admission.wait_calls_gone(std::chrono::seconds(5));
  impl_->server->Wait();
  admission.stop_watchdog();
  impl_->stopped = true;
  spdlog::info("server stopped");
}

}  // namespace slithers::server
