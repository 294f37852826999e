#pragma once
/// @file client.hpp
/// The thin C++ client of the SLITHERS planning service. One class, Client: connect with a gRPC
/// target and options, then list/get/put/delete hosted robot models, plan a path with a per-step
/// callback, track goals in closed loop, and check health. The generated gRPC/Protobuf stubs stay
/// hidden: this header speaks core types (slithers/core/...) and a few small structs of its own.
///
/// Targets are gRPC target URIs, resolved and balanced by gRPC itself (no load balancer here):
///   "localhost:50051"                         one server (DNS, default pick_first)
///   "dns:///slithers-headless.ns:50051"       every address of a name (e.g. a headless Service)
///   "ipv4:127.0.0.1:5001,127.0.0.1:5002"      a static list of replicas
/// With Options::lb_policy = "round_robin" each call (each Plan) goes to the next ready replica.
///
/// Errors are slithers::Status / slithers::Result<T>, mapped from gRPC by the protocol's one
/// mapping (slithers/convert/status.hpp): gRPC status codes map onto Code 1:1 where Code has the
/// code; OUT_OF_RANGE maps to kInvalidArgument and the others (UNKNOWN, ABORTED, UNIMPLEMENTED,
/// DATA_LOSS) to kInternal, with the gRPC code's name in the message. Messages are
/// the server's own (they name the field), unchanged; callers that show them to humans add the
/// target themselves.
///
/// Thread safety: a Client may be used from many threads at once (one channel, shared).

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "slithers/core/lie/se3.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/model/urdf.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/core/result.hpp"

namespace slithers::client {

/// Retry of idempotent calls (reads, PutRobot and Plan) that failed with UNAVAILABLE: exponential backoff
/// initial * multiplier^(attempt-1), capped at max_backoff, with +-20 % jitter.
struct RetryPolicy {
  int max_attempts = 4;  ///< total attempts, >= 1 (1 = no retry)
  std::chrono::milliseconds initial_backoff{100};
  std::chrono::milliseconds max_backoff{2000};
  double multiplier = 2.0;
};

struct Options {
  std::string target = "localhost:50051";
  /// gRPC load-balancing policy, set through the channel's service config: "" (gRPC's default,
  /// pick_first), "pick_first" or "round_robin".
  std::string lb_policy;
  /// Deadline of each unary call (list/get/put/delete/health). 0 = none.
  std::chrono::milliseconds call_timeout{30'000};
  /// Deadline of each Plan attempt (the whole stream) and of a Track session. 0 = none.
  std::chrono::milliseconds plan_timeout{0};
  /// Largest message sent or received (bytes), > 0.
  int max_message_bytes = 64 * 1024 * 1024;
  RetryPolicy retry;

  // ----- Security (see client/README.md, "Security") -----
  /// TLS on: verify the server's certificate against `tls_ca_file`, or the system's roots when it
  /// is empty. Setting any tls_* file below turns TLS on as well.
  bool tls = false;
  /// PEM CA bundle the server's certificate must chain to.
  std::string tls_ca_file;
  /// Client certificate chain and private key (PEM) for mutual TLS; both or neither.
  std::string tls_cert_file;
  std::string tls_key_file;
  /// Name checked in the server's certificate instead of the target's host (e.g. for IP targets).
  std::string tls_server_name;
  /// Bearer token sent as metadata "authorization: Bearer <token>" on every call; empty = none.
  /// Printable ASCII without spaces. Over an insecure channel it travels in clear text.
  std::string token;

  /// True when the channel uses TLS (tls or any tls_* file set).
  bool uses_tls() const { return tls || !tls_ca_file.empty() || !tls_cert_file.empty() || !tls_key_file.empty(); }
};

/// One hosted robot, as listed.
struct RobotSummary {
  std::string name;
  std::string description;
  model::BaseKind base_kind = model::BaseKind::kFixed;
  int num_variables = 0;
  int num_joints = 0;
  bool builtin = false;  ///< built into the server (cannot be replaced or deleted)
};

/// A hosted model as stored.
struct RobotEntry {
  model::RobotModel model;
  bool builtin = false;
};

struct PutReply {
  model::RobotModel model;  ///< the model as stored
  bool created = false;     ///< true: a new name; false: replaced a hosted model
};

/// A named path generator (the paper's three) with its parameters.
struct GeneratedPath {
  std::string name;  ///< "vertical_helix", "sine", "horizontal_helix"
  path::GeneratorParams params;
};

struct PlanRequest {
  /// The hosted robot to plan for; ignored when `model` is set.
  std::string robot;
  /// An inline model (not stored on the server).
  std::optional<model::RobotModel> model;
  /// The path: a named generator when set, else the explicit timed poses in `poses`.
  std::optional<GeneratedPath> generator;
  path::Path poses;
  /// Planner options. The vectors left empty (lambda_v, lambda_p, posture) take the server's
  /// defaults for the model; every scalar is sent as it is, dt included (so an explicit path's
  /// first step lasts options.dt, not the path's own spacing). headroom, headroom_weight and
  /// exact_penalty_subproblem are not sent: the server uses their defaults.
  optim::PlannerOptions options;
  /// Start state; unset = at rest at the world origin (optim::zero_state).
  std::optional<optim::State> start;
  /// Start (s) of the summary's steady-state window; unset = the server's default
  /// (metrics::kDefaultSteadyStart, 2 s).
  std::optional<double> steady_start;
  /// Up to this many already-solved steps may share one response message (throughput; the
  /// server never holds steps back to fill one). 0 or 1 = one step per message; the server caps
  /// it at 256.
  unsigned max_steps_per_message = 16;
  /// Optional id for the server's logs.
  std::string request_id;
};

/// Which attempt a step belongs to. Attempts count from 1.
struct Attempt {
  int number = 1;
  std::string replica;  ///< from the server's initial metadata "x-slithers-replica" ("" if absent)
};

/// Callbacks of one plan().
///
/// Retry contract: a plan is idempotent. When an attempt's stream breaks with UNAVAILABLE before
/// its summary arrives, plan() waits (backoff) and starts a new attempt, possibly on another
/// replica. Each attempt delivers its steps from step 0 again. So:
///   - on_step receives the Attempt it belongs to; when on_retry fires, every step delivered so
///     far belongs to a broken attempt and must be discarded by the caller;
///   - PlanResult::steps (keep_steps) holds the steps of exactly one attempt, the one that ended
///     with the summary: never a mix of two attempts.
struct PlanHooks {
  /// Every step as soon as it arrives. Return false to cancel the plan (the result then has
  /// cancelled = true and the steps up to there).
  std::function<bool(const optim::StepResult& step, const Attempt& attempt)> on_step;
  /// An attempt broke with `reason`; `next` is about to start (its replica is not known yet).
  std::function<void(const Attempt& next, const Error& reason)> on_retry;
  /// Collect the steps of the completed attempt in PlanResult::steps.
  bool keep_steps = true;
};

struct PlanResult {
  std::vector<optim::StepResult> steps;  ///< the completed attempt's steps (if keep_steps)
  std::size_t steps_solved = 0;          ///< as reported by the server's summary
  /// Every Table I metric, as computed by the server over the whole stream.
  metrics::Metrics metrics;
  bool cancelled = false;  ///< on_step returned false
  Attempt attempt;         ///< the attempt that produced this result
  std::vector<Error> failed_attempts;  ///< why earlier attempts broke, in order
};

/// Reply of a Track call: the next desired state (u, base and end-effector poses, errors...).
using TrackReply = optim::StepResult;

struct TrackRequest {
  std::string robot;                      ///< hosted robot; ignored when `model` is set
  std::optional<model::RobotModel> model;  ///< inline model
  optim::PlannerOptions options;
  std::optional<optim::State> start;
};

/// An open Track stream (bidirectional): send a goal, receive the next desired state. Not
/// retried (a closed loop has state on the server). Use from one thread at a time.
class TrackSession {
 public:
  ~TrackSession();
  TrackSession(TrackSession&&) noexcept;
  TrackSession& operator=(TrackSession&&) noexcept;

  /// Sends the goal world_T_goal for path time t (s), reached after dt seconds (<= 0: t minus
  /// the previous goal's t; for the first goal the options' dt), optionally with the robot's
  /// measured state so that this step starts from reality; waits for the server's answer.
  /// `preview`: the goals known after this one (times after t, increasing; at most 100), the
  /// horizon of a lookahead step (TrackRequest.options.lookahead = N uses the first N - 1).
  Result<TrackReply> step(const lie::SE3& world_T_goal, double t, double dt = 0.0,
                          const std::optional<optim::State>& measured = std::nullopt,
                          std::span<const path::TimedPose> preview = {});
  /// Half-closes the stream and returns the call's final status.
  Status finish();
  /// The replica serving this stream.
  const std::string& replica() const;

 private:
  friend class Client;
  struct Impl;
  explicit TrackSession(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

enum class ServingStatus { kUnknown, kServing, kNotServing, kServiceUnknown };
std::string_view to_string(ServingStatus s) noexcept;

struct HealthReply {
  ServingStatus status = ServingStatus::kUnknown;
  std::string replica;  ///< if the server sent "x-slithers-replica"
};

/// Checks the option values, without reading anything: target non-empty, known lb_policy,
/// positive sizes and attempts, deadlines >= 0, cert and key together, tls_server_name only with
/// TLS. INVALID_ARGUMENT naming the option. Client::connect() starts with it; a caller that
/// treats a bad value apart from unusable security material (the CLI's exit codes 2 and 6) calls
/// it first.
Status check_options(const Options& options);

class Client {
 public:
  /// check_options(), then the security material: the token's characters and the TLS files
  /// (readable, PEM), INVALID_ARGUMENT naming the option; then creates the channel (INTERNAL if
  /// gRPC makes none). Does not contact the server: gRPC connects (and does the TLS handshake) on
  /// the first call; a handshake failure (wrong CA, name mismatch, client certificate refused) is
  /// UNAVAILABLE.
  static Result<Client> connect(const Options& options);

  ~Client();
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  const Options& options() const;

  Result<std::vector<RobotSummary>> list_robots() const;
  /// NOT_FOUND for an unknown name.
  Result<RobotEntry> get_robot(std::string_view name) const;
  /// Creates or replaces a hosted model; returns the model as stored. Built-in names:
  /// FAILED_PRECONDITION.
  Result<PutReply> put_robot(const model::RobotModel& model) const;
  /// Creates or replaces a hosted model imported by the server from URDF text; returns the
  /// imported model.
  Result<PutReply> put_robot_urdf(std::string_view urdf_text, const model::UrdfImportOptions& import,
                                  std::string_view description = "") const;
  /// Not retried (a retry after a lost reply would report NOT_FOUND).
  Status delete_robot(std::string_view name) const;

  /// Streams a plan; see PlanHooks for the retry contract. Errors: the server's status of the
  /// last attempt (INVALID_ARGUMENT, NOT_FOUND, ...), or UNAVAILABLE after max_attempts.
  Result<PlanResult> plan(const PlanRequest& request, const PlanHooks& hooks = {}) const;

  /// Opens a Track stream; the server validates the request on the first step.
  Result<TrackSession> track(const TrackRequest& request) const;

  /// grpc.health.v1.Health/Check of `service` ("" = the whole server). One attempt.
  Result<HealthReply> health(std::string_view service = "") const;

 private:
  struct Impl;
  explicit Client(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace slithers::client
