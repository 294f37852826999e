#include "slithers/client/client.hpp"

#include <fmt/format.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>

#include "slithers/convert/convert.hpp"
#include "slithers/convert/protocol.hpp"
#include "slithers/convert/status.hpp"
#include "slithers/core/io/file.hpp"
#include "grpc/health/v1/health.grpc.pb.h"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::client {

namespace v1 = ::slithers::v1;

std::string_view to_string(ServingStatus s) noexcept {
  switch (s) {
    case ServingStatus::kUnknown: return "UNKNOWN";
    case ServingStatus::kServing: return "SERVING";
    case ServingStatus::kNotServing: return "NOT_SERVING";
    case ServingStatus::kServiceUnknown: return "SERVICE_UNKNOWN";
  }
  return "UNKNOWN";
}

namespace {

std::string replica_of(const grpc::ClientContext& ctx) {
  const auto& md = ctx.GetServerInitialMetadata();
  const auto it = md.find(convert::kReplicaMetadataKey);
  if (it == md.end()) return {};
  return std::string(it->second.data(), it->second.size());
}

template <typename Duration>
void set_timeout(grpc::ClientContext& ctx, Duration timeout) {
  if (timeout.count() > 0) ctx.set_deadline(std::chrono::system_clock::now() + timeout);
}

/// Fills a request's robot oneof (name or inline model).
template <typename Msg>
Status set_robot(Msg& msg, const std::string& robot, const std::optional<model::RobotModel>& model) {
  if (model) {
    *msg.mutable_model() = convert::to_proto(*model);
  } else {
    if (robot.empty()) return invalid_argument("robot: expected a hosted robot name or an inline model");
    msg.set_robot_name(robot);
  }
  return Status::Ok();
}

/// Reads a PEM file for the channel credentials; INVALID_ARGUMENT naming the option and the path.
Result<std::string> read_pem(const std::string& path, std::string_view option, std::string_view begin_marker) {
  auto text = io::read_file(path, io::kMaxTextFileBytes);
  if (!text) return invalid_argument(fmt::format("{}: {}", option, text.error().message));
  if (text->find(begin_marker) == std::string::npos)
    return invalid_argument(fmt::format("{}: '{}' is not PEM (no \"{}\" line)", option, path, begin_marker));
  return text;
}

/// Channel credentials of the options: TLS (server verified; optional client certificate) or
/// insecure. The option values are checked already (check_options).
Result<std::shared_ptr<grpc::ChannelCredentials>> channel_credentials(const Options& o) {
  if (!o.uses_tls()) return grpc::InsecureChannelCredentials();
  grpc::SslCredentialsOptions ssl;
  if (!o.tls_ca_file.empty()) {
    auto ca = read_pem(o.tls_ca_file, "tls_ca_file", "-----BEGIN CERTIFICATE-----");
    if (!ca) return std::move(ca).error();
    ssl.pem_root_certs = std::move(ca).value();
  }
  if (!o.tls_cert_file.empty()) {
    auto cert = read_pem(o.tls_cert_file, "tls_cert_file", "-----BEGIN CERTIFICATE-----");
    if (!cert) return std::move(cert).error();
    auto key = read_pem(o.tls_key_file, "tls_key_file", "PRIVATE KEY-----");
    if (!key) return std::move(key).error();
    ssl.pem_cert_chain = std::move(cert).value();
    ssl.pem_private_key = std::move(key).value();
  }
  return grpc::SslCredentials(ssl);
}

/// The token rule is the protocol's (convert::find_bad_token_char); the message never shows the token.
Status check_token(std::string_view token) {
  const std::size_t bad = convert::find_bad_token_char(token);
  if (bad == std::string_view::npos) return Status::Ok();
  return invalid_argument(fmt::format("token: character {} is not printable ASCII without spaces (0x{:02x})", bad + 1,
                                      static_cast<unsigned>(static_cast<unsigned char>(token[bad]))));
}

}  // namespace

struct Client::Impl {
  Options options;
  std::string authorization;  ///< "Bearer <token>", or empty
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::PlannerService::Stub> stub;
  std::unique_ptr<grpc::health::v1::Health::Stub> health;
  mutable std::mutex rng_mu;
  mutable std::minstd_rand rng{std::random_device{}()};

  /// Per-call metadata: the bearer token.
  void authorize(grpc::ClientContext& ctx) const {
    if (!authorization.empty()) ctx.AddMetadata(convert::kAuthorizationMetadataKey, authorization);
  }

  std::chrono::milliseconds backoff(int attempt) const {
    const auto& r = options.retry;
    double ms = static_cast<double>(r.initial_backoff.count()) * std::pow(r.multiplier, attempt - 1);
    ms = std::min(ms, static_cast<double>(r.max_backoff.count()));
    double jitter = 1.0;
    {
      std::lock_guard lock(rng_mu);
      jitter = std::uniform_real_distribution<double>(0.8, 1.2)(rng);
    }
    return std::chrono::milliseconds(std::llround(std::max(0.0, ms * jitter)));
  }

  /// Runs a unary call with retries on UNAVAILABLE (if `retry`).
  template <typename Req, typename Resp, typename Method>
  Result<Resp> unary(Method method, const Req& req, bool retry) const {
    const int attempts = retry ? options.retry.max_attempts : 1;
    for (int attempt = 1;; ++attempt) {
      grpc::ClientContext ctx;
      set_timeout(ctx, options.call_timeout);
      authorize(ctx);
      Resp resp;
      const grpc::Status st = (stub.get()->*method)(&ctx, req, &resp);
      if (st.ok()) return resp;
      Error e = convert::from_grpc_status(st);
      if (e.code != Code::kUnavailable || attempt >= attempts) {
        if (e.code == Code::kUnavailable && attempts > 1)
          e.message = fmt::format("{} (after {} attempts)", e.message, attempt);
        return e;
      }
      std::this_thread::sleep_for(backoff(attempt));
    }
  }
};

Status check_options(const Options& options) {
  if (options.target.empty()) return invalid_argument("target: expected a gRPC target, got an empty string");
  if (!options.lb_policy.empty() && options.lb_policy != "pick_first" && options.lb_policy != "round_robin")
    return invalid_argument(
        fmt::format("lb_policy: expected \"\", \"pick_first\" or \"round_robin\", got \"{}\"", options.lb_policy));
  if (options.max_message_bytes <= 0)
    return invalid_argument(fmt::format("max_message_bytes: expected > 0, got {}", options.max_message_bytes));
  if (options.retry.max_attempts < 1)
    return invalid_argument(fmt::format("retry.max_attempts: expected >= 1, got {}", options.retry.max_attempts));
  if (!(options.retry.multiplier >= 1.0) || !std::isfinite(options.retry.multiplier))
    return invalid_argument(fmt::format("retry.multiplier: expected finite >= 1, got {}", options.retry.multiplier));
  if (options.retry.initial_backoff.count() < 0 || options.retry.max_backoff.count() < 0)
    return invalid_argument("retry: backoff durations must be >= 0");
  if (options.call_timeout.count() < 0 || options.plan_timeout.count() < 0)
    return invalid_argument("call_timeout, plan_timeout: expected >= 0");
  if (options.tls_cert_file.empty() != options.tls_key_file.empty())
    return invalid_argument(options.tls_cert_file.empty()
                                ? "tls_key_file: needs tls_cert_file (the client certificate) too"
                                : "tls_cert_file: needs tls_key_file (its private key) too");
  if (!options.tls_server_name.empty() && !options.uses_tls())
    return invalid_argument("tls_server_name: only meaningful with TLS (set tls or tls_ca_file)");
  return Status::Ok();
}

Result<Client> Client::connect(const Options& options) {
  if (Status s = check_options(options); !s) return s.error();
  if (Status s = check_token(options.token); !s) return s.error();
  auto creds = channel_credentials(options);
  if (!creds) return std::move(creds).error();

  auto impl = std::make_shared<Impl>();
  impl->options = options;
  if (!options.token.empty()) impl->authorization = convert::authorization_value(options.token);
  grpc::ChannelArguments args;
  if (!options.tls_server_name.empty()) args.SetSslTargetNameOverride(options.tls_server_name);
  args.SetMaxReceiveMessageSize(options.max_message_bytes);
  args.SetMaxSendMessageSize(options.max_message_bytes);
  // Our own retry (whole-plan restarts) replaces gRPC's transparent retries of streams.
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 0);
  if (!options.lb_policy.empty())
    args.SetServiceConfigJSON(fmt::format(R"({{"loadBalancingConfig":[{{"{}":{{}}}}]}})", options.lb_policy));
  impl->channel = grpc::CreateCustomChannel(options.target, *creds, args);
  if (!impl->channel) return Error{Code::kInternal, fmt::format("target \"{}\": cannot create a channel", options.target)};
  impl->stub = v1::PlannerService::NewStub(impl->channel);
  impl->health = grpc::health::v1::Health::NewStub(impl->channel);
  return Client(std::move(impl));
}

Client::Client(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

const Options& Client::options() const { return impl_->options; }

Result<std::vector<RobotSummary>> Client::list_robots() const {
  auto resp = impl_->unary<v1::ListRobotsRequest, v1::ListRobotsResponse>(&v1::PlannerService::Stub::ListRobots,
                                                                          v1::ListRobotsRequest{}, true);
  if (!resp) return std::move(resp).error();
  std::vector<RobotSummary> out;
  out.reserve(static_cast<std::size_t>(resp->robots_size()));
  for (int i = 0; i < resp->robots_size(); ++i) {
    const auto& r = resp->robots(i);
    RobotSummary s;
    s.name = r.name();
    s.description = r.description();
    auto kind = convert::base_kind_from_proto(r.base_kind(), fmt::format("robots[{}].base_kind", i),
                                              model::BaseKind::kFixed);
    if (!kind) return Error{Code::kInternal, "server sent " + kind.error().message};
    s.base_kind = *kind;
    s.num_variables = static_cast<int>(r.num_variables());
    s.num_joints = static_cast<int>(r.num_joints());
    s.builtin = r.builtin();
    out.push_back(std::move(s));
  }
  return out;
}

Result<RobotEntry> Client::get_robot(std::string_view name) const {
  v1::GetRobotRequest req;
  req.set_name(std::string(name));
  auto resp = impl_->unary<v1::GetRobotRequest, v1::GetRobotResponse>(&v1::PlannerService::Stub::GetRobot, req, true);
  if (!resp) return std::move(resp).error();
  auto m = convert::model_from_proto(resp->model(), "model");
  if (!m) return Error{Code::kInternal, "server sent an invalid model: " + m.error().message};
  return RobotEntry{**m, resp->builtin()};
}

namespace {
Result<PutReply> put_reply(Result<v1::PutRobotResponse> resp) {
  if (!resp) return std::move(resp).error();
  auto m = convert::model_from_proto(resp->model(), "model");
  if (!m) return Error{Code::kInternal, "server sent an invalid model: " + m.error().message};
  return PutReply{**m, resp->created()};
}
}  // namespace

Result<PutReply> Client::put_robot(const model::RobotModel& model) const {
  v1::PutRobotRequest req;
  *req.mutable_model() = convert::to_proto(model);
  return put_reply(impl_->unary<v1::PutRobotRequest, v1::PutRobotResponse>(&v1::PlannerService::Stub::PutRobot, req, true));
}

Result<PutReply> Client::put_robot_urdf(std::string_view urdf_text, const model::UrdfImportOptions& import,
                                        std::string_view description) const {
  v1::PutRobotRequest req;
  auto* u = req.mutable_urdf();
  u->set_text(std::string(urdf_text));
  u->set_name(import.name);
  u->set_base_link(import.base_link);
  u->set_tip_link(import.tip_link);
  u->set_base_kind(convert::to_proto(import.base_kind));
  for (const auto& iv : import.base_velocity) *u->add_base_velocity() = convert::to_proto(iv);
  for (const double a : import.base_max_acceleration) u->add_base_max_acceleration(a);
  u->set_description(std::string(description));
  return put_reply(impl_->unary<v1::PutRobotRequest, v1::PutRobotResponse>(&v1::PlannerService::Stub::PutRobot, req, true));
}

Status Client::delete_robot(std::string_view name) const {
  v1::DeleteRobotRequest req;
  req.set_name(std::string(name));
  auto resp = impl_->unary<v1::DeleteRobotRequest, v1::DeleteRobotResponse>(
      &v1::PlannerService::Stub::DeleteRobot, req, false);
  if (!resp) return std::move(resp).error();
  return Status::Ok();
}

Result<PlanResult> Client::plan(const PlanRequest& request, const PlanHooks& hooks) const {
  v1::PlanRequest msg;
  if (Status s = set_robot(msg, request.robot, request.model); !s) return s.error();
  if (request.generator) {
    auto* g = msg.mutable_path()->mutable_generator();
    g->set_name(request.generator->name);
    const auto& p = request.generator->params;
    g->set_duration(p.duration);
    g->set_dt(p.dt);
    if (std::isfinite(p.a)) g->set_a(p.a);
    if (std::isfinite(p.b)) g->set_b(p.b);
  } else {
    if (request.poses.empty()) return invalid_argument("path: expected a generator or at least one pose, got none");
    auto* poses = msg.mutable_path()->mutable_poses();
    for (const auto& tp : request.poses) convert::to_proto(tp, poses->add_poses());
  }
  *msg.mutable_options() = convert::to_proto(request.options);
  if (request.start) *msg.mutable_start() = convert::to_proto(*request.start);
  if (request.steady_start) msg.set_steady_start(*request.steady_start);
  msg.set_max_steps_per_message(request.max_steps_per_message);
  msg.set_request_id(request.request_id);

  const int max_attempts = impl_->options.retry.max_attempts;
  PlanResult result;
  for (int number = 1;; ++number) {
    grpc::ClientContext ctx;
    set_timeout(ctx, impl_->options.plan_timeout);
    impl_->authorize(ctx);
    Attempt attempt{number, {}};
    std::vector<optim::StepResult> steps;
    std::size_t received = 0;
    bool have_md = false, have_summary = false, cancelled = false;
    std::optional<Error> bad;  // the server sent something we cannot use: not retried
    v1::Summary summary;

    auto reader = impl_->stub->Plan(&ctx, msg);
    auto on_step = [&](const v1::StepResult& sp) {
      if (cancelled || bad) return;
      auto s = convert::step_from_proto(sp, fmt::format("step[{}]", received));
      if (!s) {
        bad = Error{Code::kInternal, "server sent an invalid step: " + s.error().message};
        ctx.TryCancel();
        return;
      }
      if (s->step != static_cast<int>(received)) {
        bad = Error{Code::kInternal, fmt::format("server sent step {} where step {} was expected", s->step, received)};
        ctx.TryCancel();
        return;
      }
      ++received;
      if (hooks.on_step && !hooks.on_step(*s, attempt)) {
        cancelled = true;
        ctx.TryCancel();
      }
      if (hooks.keep_steps) steps.push_back(std::move(s).value());
    };

    v1::PlanResponse resp;
    while (reader->Read(&resp)) {
      if (!have_md) {
        attempt.replica = replica_of(ctx);
        have_md = true;
      }
      switch (resp.payload_case()) {
        case v1::PlanResponse::kStep: on_step(resp.step()); break;
        case v1::PlanResponse::kBatch:
          for (const auto& sp : resp.batch().steps()) on_step(sp);
          break;
        case v1::PlanResponse::kSummary:
          summary = resp.summary();
          have_summary = true;
          break;
        default:
          if (!bad) bad = Error{Code::kInternal, "server sent an empty PlanResponse"};
          ctx.TryCancel();
      }
    }
    const grpc::Status st = reader->Finish();
    if (!have_md) attempt.replica = replica_of(ctx);
    if (attempt.replica.empty() && have_summary) attempt.replica = summary.replica_id();

    if (cancelled) {
      result.steps = std::move(steps);
      result.steps_solved = received;
      result.cancelled = true;
      result.attempt = attempt;
      return result;
    }
    if (bad) return *bad;
    if (have_summary) {
      // The summary is the last message: the result is complete even if the call's trailer was
      // lost (the replica died right after it).
      if (summary.steps_solved() != received)
        return Error{Code::kInternal, fmt::format("server's summary counts {} steps, {} arrived",
                                                  summary.steps_solved(), received)};
      result.steps = std::move(steps);
      result.steps_solved = received;
      result.metrics = convert::metrics_from_proto(summary);
      result.attempt = attempt;
      return result;
    }
    Error e = st.ok() ? Error{Code::kUnavailable,
                              fmt::format("the stream ended after {} steps without a summary", received)}
                      : convert::from_grpc_status(st);
    if (e.code != Code::kUnavailable) return e;
    result.failed_attempts.push_back(e);
    if (number >= max_attempts) {
      if (max_attempts > 1) e.message = fmt::format("{} (after {} attempts)", e.message, number);
      return e;
    }
    if (hooks.on_retry) hooks.on_retry(Attempt{number + 1, {}}, e);
    std::this_thread::sleep_for(impl_->backoff(number));
  }
}

// ----- Track -----

struct TrackSession::Impl {
  std::shared_ptr<grpc::Channel> channel;  ///< keeps the connection alive
  std::unique_ptr<grpc::ClientContext> ctx;
  std::unique_ptr<grpc::ClientReaderWriter<v1::TrackRequest, v1::TrackResponse>> stream;
  std::string replica;
  bool closed = false;
  std::optional<Error> failed;

  Error finish_with_status() {
    if (!closed) {
      stream->WritesDone();
      closed = true;
    }
    const grpc::Status st = stream->Finish();
    failed = st.ok() ? Error{Code::kInternal, "the server closed the Track stream"} : convert::from_grpc_status(st);
    return *failed;
  }
};

TrackSession::TrackSession(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TrackSession::~TrackSession() {
  if (impl_ && !impl_->failed) {
    impl_->ctx->TryCancel();
    (void)impl_->stream->Finish();
  }
}
TrackSession::TrackSession(TrackSession&&) noexcept = default;
TrackSession& TrackSession::operator=(TrackSession&&) noexcept = default;

const std::string& TrackSession::replica() const { return impl_->replica; }

Result<TrackReply> TrackSession::step(const lie::SE3& world_T_goal, double t, double dt,
                                      const std::optional<optim::State>& measured,
                                      std::span<const path::TimedPose> preview) {
  auto& im = *impl_;
  if (im.failed) return *im.failed;
  if (im.closed) return Error{Code::kFailedPrecondition, "track: the session is finished"};
  v1::TrackRequest req;
  auto* g = req.mutable_goal();
  g->set_t(t);
  convert::to_proto(world_T_goal, g->mutable_goal());
  if (dt > 0.0) g->set_dt(dt);
  if (measured) *g->mutable_measured() = convert::to_proto(*measured);
  for (const auto& p : preview) {
    auto* pp = g->add_preview();
    pp->set_t(p.t);
    convert::to_proto(p.pose, pp->mutable_pose());
  }
  if (!im.stream->Write(req)) return im.finish_with_status();
  v1::TrackResponse resp;
  if (!im.stream->Read(&resp)) return im.finish_with_status();
  if (im.replica.empty()) im.replica = replica_of(*im.ctx);
  auto s = convert::step_from_proto(resp.step(), "step");
  if (!s) return Error{Code::kInternal, "server sent an invalid step: " + s.error().message};
  return std::move(s).value();
}

Status TrackSession::finish() {
  auto& im = *impl_;
  if (im.failed) {
    if (im.failed->code == Code::kOk) return Status::Ok();
    return *im.failed;
  }
  if (!im.closed) {
    im.stream->WritesDone();
    im.closed = true;
  }
  v1::TrackResponse extra;
  while (im.stream->Read(&extra)) {
  }
  const grpc::Status st = im.stream->Finish();
  im.failed = convert::from_grpc_status(st);
  if (st.ok()) return Status::Ok();
  return *im.failed;
}

Result<TrackSession> Client::track(const TrackRequest& request) const {
  v1::TrackRequest first;
  auto* start = first.mutable_start();
  if (Status s = set_robot(*start, request.robot, request.model); !s) return s.error();
  *start->mutable_options() = convert::to_proto(request.options);
  if (request.start) *start->mutable_start() = convert::to_proto(*request.start);

  auto im = std::make_unique<TrackSession::Impl>();
  im->channel = impl_->channel;
  im->ctx = std::make_unique<grpc::ClientContext>();
  set_timeout(*im->ctx, impl_->options.plan_timeout);
  impl_->authorize(*im->ctx);
  im->stream = impl_->stub->Track(im->ctx.get());
  if (!im->stream->Write(first)) {
    const Error e = im->finish_with_status();
    return e;
  }
  return TrackSession(std::move(im));
}

// ----- Health -----

Result<HealthReply> Client::health(std::string_view service) const {
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(std::string(service));
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  set_timeout(ctx, impl_->options.call_timeout);
  impl_->authorize(ctx);
  const grpc::Status st = impl_->health->Check(&ctx, req, &resp);
  HealthReply reply;
  reply.replica = replica_of(ctx);
  if (!st.ok()) {
    if (st.error_code() == grpc::StatusCode::NOT_FOUND) {
      reply.status = ServingStatus::kServiceUnknown;
      return reply;
    }
    return convert::from_grpc_status(st);
  }
  switch (resp.status()) {
    case grpc::health::v1::HealthCheckResponse::SERVING: reply.status = ServingStatus::kServing; break;
    case grpc::health::v1::HealthCheckResponse::NOT_SERVING: reply.status = ServingStatus::kNotServing; break;
    case grpc::health::v1::HealthCheckResponse::SERVICE_UNKNOWN: reply.status = ServingStatus::kServiceUnknown; break;
    default: reply.status = ServingStatus::kUnknown;
  }
  return reply;
}

}  // namespace slithers::client
