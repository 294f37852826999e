#include "slithers/server/server.hpp"

#include <fmt/format.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "slithers/convert/convert.hpp"
#include "slithers/convert/protocol.hpp"
#include "slithers/convert/status.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/requests.hpp"
#include "slithers/server/security.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::server {
namespace {

namespace v1 = ::slithers::v1;
using convert::kReplicaMetadataKey;
using convert::to_grpc_status;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string status_text(const grpc::Status& s) {
  if (s.ok()) return "OK";
  // Messages quote client fields (names): escaped and cut like them.
  return fmt::format("{} ({})", code_name(static_cast<Code>(s.error_code())), log_safe(s.error_message(), 512));
}

/// A streaming call refused up front: finishes with a status and deletes itself.
template <class Base>
class Refusal final : public Base {
 public:
  explicit Refusal(grpc::Status status) { this->Finish(std::move(status)); }
  void OnDone() override { delete this; }
};

/// A Plan or Track call that shutdown can stop.
class StoppableCall {
 public:
  virtual ~StoppableCall() = default;
  virtual void stop_for_shutdown() = 0;
  /// Called about once a second by the watchdog, with Shared::mu held: enforce ceilings.
  virtual void on_tick(std::chrono::system_clock::time_point /*now*/) {}
};

/// The deadline a call runs under: the client's, or `ceiling_s` after the call began when that
/// is earlier (ceiling 0: the client's only). `*by_ceiling` tells which one binds.
std::chrono::system_clock::time_point call_deadline(const grpc::CallbackServerContext& ctx, double ceiling_s,
                                                    bool* by_ceiling) {
  const auto client = ctx.deadline();
  *by_ceiling = false;
  if (ceiling_s <= 0.0) return client;
  const auto ceiling = std::chrono::system_clock::now() +
                       std::chrono::duration_cast<std::chrono::system_clock::duration>(
                           std::chrono::duration<double>(ceiling_s));
  if (ceiling < client) {
    *by_ceiling = true;
    return ceiling;
  }
  return client;
}

}  // namespace

/// State shared by the service and its calls.
struct Shared {
  ServerConfig config;
  std::unique_ptr<ModelRepository> repo;
  Authorizer auth;  // security.hpp: checked first by every slithers.v1 handler
  std::atomic<bool> draining{false};
  /// Admission slots (--max-concurrent-plans) held by Plan/Track calls that have not yet decided
  /// their final status. A call frees its slot before its status can reach the client, so a client
  /// that calls again at once is never refused by its own finished call.
  std::atomic<int> slots{0};
  /// Plan/Track reactors alive (active_calls(), wait_idle(), shutdown).
  std::atomic<int> active{0};
  std::atomic<std::uint64_t> steps_total{0};
  mutable std::mutex mu;
  mutable std::condition_variable idle_cv;
  std::set<StoppableCall*> calls;  // guarded by mu
  bool watchdog_stop = false;      // guarded by mu

  /// A slot and an active call, or false at the limit.
  bool try_acquire() {
    if (slots.fetch_add(1) >= config.max_concurrent_plans) {
      slots.fetch_sub(1);
      return false;
    }
    active.fetch_add(1);
    return true;
  }
  void release_slot() { slots.fetch_sub(1); }
  /// Bytes (estimated) held by Plan calls in progress, within --max-inflight-bytes.
  std::atomic<std::size_t> inflight_bytes{0};
  /// Reserves `bytes` of the in-flight budget, or false if they do not fit.
  bool try_reserve(std::size_t bytes) {
    const std::size_t budget = config.max_inflight_bytes;
    std::size_t cur = inflight_bytes.load();
    do {
      if (budget > 0 && (bytes > budget || cur > budget - bytes)) return false;
    } while (!inflight_bytes.compare_exchange_weak(cur, cur + bytes));
    return true;
  }
  void unreserve(std::size_t bytes) { inflight_bytes.fetch_sub(bytes); }
  /// The reactor is gone.
  void release() {
    active.fetch_sub(1);
    std::lock_guard l(mu);
    idle_cv.notify_all();
  }
  /// Undoes try_acquire() for a call refused before it got a reactor.
  void abandon() {
    release_slot();
    release();
  }
  void add_call(StoppableCall* c) {
    std::lock_guard l(mu);
    calls.insert(c);
  }
  void remove_call(StoppableCall* c) {
    std::lock_guard l(mu);
    calls.erase(c);
    idle_cv.notify_all();
  }
};

namespace {

/// The admission slot of one call, freed once: when the call decides its final status, or at the
/// latest in OnDone.
class Slot {
 public:
  explicit Slot(Shared& shared) : shared_(shared) {}
  void release() {
    if (!released_.exchange(true)) shared_.release_slot();
  }

 private:
  Shared& shared_;
  std::atomic<bool> released_{false};
};

/// A Plan call that held at least this much memory trims the allocator when it ends.
constexpr std::size_t kTrimAfterBytes = 4u << 20;

/// Estimated bytes a Plan call holds (Shared::try_reserve): its path (and the accumulator's
/// per-step data), the queue of solved steps and the message being written. The request itself is
/// released once converted (Plan()).
constexpr std::size_t kPerPoseBytes = sizeof(path::TimedPose) + 64;
constexpr std::size_t kQueuedStepBytes = 1024;
std::size_t plan_bytes(const PlanJob& job) {
  return job.path.capacity() * kPerPoseBytes + (kPlanQueueCapacity + job.batch) * kQueuedStepBytes;
}

grpc::Status unavailable_draining() {
  return {grpc::StatusCode::UNAVAILABLE, "server is shutting down; retry on another replica"};
}

class PlanReactor final : public grpc::ServerWriteReactor<v1::PlanResponse>, public StoppableCall {
 public:
  PlanReactor(Shared& shared, grpc::CallbackServerContext* ctx, PlanJob job, optim::StepPlanner planner,
              Clock::time_point t0, std::size_t reserved_bytes)
      : shared_(shared),
        reserved_bytes_(reserved_bytes),
        ctx_(ctx),
        job_(std::move(job)),
        planner_(std::move(planner)),
        accumulator_(*job_.model, job_.start, job_.steady_start),
        t0_(t0),
        peer_(ctx->peer()) {
    shared_.add_call(this);
    thread_ = std::thread([this] { run(); });
  }

  void OnWriteDone(bool ok) override {
    {
      std::lock_guard l(mu_);
      write_in_flight_ = false;
      ++writes_done_;
      if (!ok && stop_ == Stop::kNone) stop_ = Stop::kClient;
    }
    space_cv_.notify_all();
    pump();
  }

  void OnCancel() override {
    {
      std::lock_guard l(mu_);
      if (stop_ == Stop::kNone) stop_ = Stop::kClient;
    }
    space_cv_.notify_all();
    pump();
  }

  void OnDone() override {
    if (thread_.joinable()) thread_.join();
    shared_.remove_call(this);
    slot_.release();
    log_done();
    Shared& shared = shared_;
    const std::size_t reserved = reserved_bytes_;
    delete this;
    // The path and the queue are freed now; a large call hands its pages back to the system
    // (glibc keeps freed memory in its arenas otherwise: RSS stayed at 339-524 MB after 16
    // cancelled 100 000-pose plans).
    if (reserved >= kTrimAfterBytes) ::malloc_trim(0);
    shared.unreserve(reserved);
    shared.release();
  }

  void stop_for_shutdown() override {
    {
      std::lock_guard l(mu_);
      if (stop_ == Stop::kNone) stop_ = Stop::kShutdown;
    }
    space_cv_.notify_all();
    pump();
  }

 private:
  enum class Stop { kNone, kClient, kShutdown };

  void run() {
    bool by_ceiling = false;
    const auto deadline = call_deadline(*ctx_, shared_.config.max_plan_seconds, &by_ceiling);
    const std::size_t n = job_.path.size();
    bool deadline_hit = false;
    for (std::size_t i = 0; i < n; ++i) {
      {
        std::lock_guard l(mu_);
        if (stop_ != Stop::kNone) break;
      }
      if (std::chrono::system_clock::now() >= deadline) {
        deadline_hit = true;
        break;
      }
      const double h = i == 0 ? job_.options.dt : job_.path[i].t - job_.path[i - 1].t;
      const optim::StepResult r = planner_.step(job_.path[i].pose, job_.path[i].t, h);
      shared_.steps_total.fetch_add(1, std::memory_order_relaxed);
      accumulator_.add(r);
      ++solved_;
      v1::StepResult pr;
      convert::to_proto(r, &pr);
      if (!push(std::move(pr))) break;
    }
    {
      std::lock_guard l(mu_);
      if (stop_ == Stop::kClient) {
        final_ = grpc::Status(grpc::StatusCode::CANCELLED,
                              fmt::format("cancelled by the client after {} of {} steps", solved_, n));
      } else if (stop_ == Stop::kShutdown) {
        final_ = grpc::Status(grpc::StatusCode::UNAVAILABLE,
                              fmt::format("server shutting down: plan stopped after {} of {} steps; retry on another "
                                          "replica",
                                          solved_, n));
      } else if (deadline_hit) {
        final_ = grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                              by_ceiling ? fmt::format("deadline exceeded after {} of {} steps: the server's ceiling for "
                                                       "a Plan call is {} s (--max-plan-seconds)",
                                                       solved_, n, shared_.config.max_plan_seconds)
                                         : fmt::format("deadline exceeded after {} of {} steps", solved_, n));
      } else {
        metrics_ = accumulator_.result();
        summary_msg_.mutable_summary()->CopyFrom(convert::to_proto(*metrics_, solved_));
        summary_msg_.mutable_summary()->set_wall_time_s(ms_since(t0_) / 1000.0);
        summary_msg_.mutable_summary()->set_replica_id(shared_.config.replica_id);
        final_ = grpc::Status::OK;
      }
      producer_done_ = true;
    }
    pump();  // last touch of `this` by this thread
  }

  /// Queues a solved step, waiting while the queue is full (back-pressure). False if stopped.
  bool push(v1::StepResult&& step) {
    {
      std::unique_lock l(mu_);
      space_cv_.wait(l, [&] { return queue_.size() < kPlanQueueCapacity || stop_ != Stop::kNone; });
      if (stop_ != Stop::kNone) return false;
      queue_.push_back(std::move(step));
    }
    pump();
    return true;
  }

  /// Starts the next write or the finish, if nothing is in flight. Any thread.
  void pump() {
    enum class Act { kWrite, kWriteAndFinish, kFinish } act;
    grpc::WriteOptions options;
    grpc::Status status;
    {
      std::lock_guard l(mu_);
      if (write_in_flight_ || finished_) return;
      if (stop_ != Stop::kNone) {
        if (!producer_done_) return;  // the solver thread finishes it
        finished_ = true;
        act = Act::kFinish;
        status = final_;
      } else if (!queue_.empty()) {
        response_.Clear();
        if (job_.batch <= 1 || queue_.size() == 1) {
          *response_.mutable_step() = std::move(queue_.front());
          queue_.pop_front();
        } else {
          auto* batch = response_.mutable_batch();
          for (std::uint32_t k = 0; k < job_.batch && !queue_.empty(); ++k) {
            *batch->add_steps() = std::move(queue_.front());
            queue_.pop_front();
          }
        }
        // Coalesce only while another step is already queued, and never on the first write
        // (MEASURED.md: a hinted first write stalled the stream).
        if (writes_started_ > 0 && !queue_.empty()) options.set_buffer_hint();
        ++writes_started_;
        write_in_flight_ = true;
        act = Act::kWrite;
      } else if (producer_done_) {
        finished_ = true;
        status = final_;
        act = status.ok() ? Act::kWriteAndFinish : Act::kFinish;
      } else {
        return;
      }
    }
    switch (act) {
      case Act::kWrite:
        space_cv_.notify_all();
        StartWrite(&response_, options);
        break;
      case Act::kWriteAndFinish:
        slot_.release();
        StartWriteAndFinish(&summary_msg_, grpc::WriteOptions(), status);
        break;
      case Act::kFinish:
        slot_.release();
        Finish(status);
        break;
    }
  }

  void log_done() {
    const double ms = ms_since(t0_);
    if (final_.ok() && metrics_) {
      spdlog::info("Plan peer={} robot={} id={} steps={} duration_ms={:.1f} position_rmse_m={:.3g} "
                   "rotation_rmse_rad={:.3g} status=OK",
                   peer_, log_safe(job_.robot), log_safe(job_.request_id), solved_, ms, metrics_->whole.position_rmse,
                   metrics_->whole.rotation_rmse);
    } else {
      spdlog::info("Plan peer={} robot={} id={} steps={}/{} duration_ms={:.1f} status={}", peer_,
                   log_safe(job_.robot), log_safe(job_.request_id), solved_, job_.path.size(), ms, status_text(final_));
    }
  }

  Shared& shared_;
  std::size_t reserved_bytes_;  // of Shared::inflight_bytes, returned in OnDone
  Slot slot_{shared_};
  grpc::CallbackServerContext* ctx_;
  PlanJob job_;
  optim::StepPlanner planner_;
  metrics::Accumulator accumulator_;
  Clock::time_point t0_;
  std::string peer_;
  std::thread thread_;

  std::mutex mu_;
  std::condition_variable space_cv_;
  std::deque<v1::StepResult> queue_;       // guarded by mu_
  bool write_in_flight_ = false;           // guarded by mu_
  bool producer_done_ = false;             // guarded by mu_
  bool finished_ = false;                  // guarded by mu_
  Stop stop_ = Stop::kNone;                // guarded by mu_
  std::uint64_t writes_started_ = 0, writes_done_ = 0;
  grpc::Status final_;
  std::optional<metrics::Metrics> metrics_;
  std::size_t solved_ = 0;  // written by the solver thread only; read after producer_done_
  v1::PlanResponse response_;
  v1::PlanResponse summary_msg_;
};

// ---------------------------------------------------------------------------------------------
// Track
// ---------------------------------------------------------------------------------------------

class TrackReactor final : public grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>,
                           public StoppableCall {
 public:
  TrackReactor(Shared& shared, grpc::CallbackServerContext* ctx, Clock::time_point t0)
      : shared_(shared), ctx_(ctx), t0_(t0), peer_(ctx->peer()) {
    deadline_ = call_deadline(*ctx_, shared_.config.max_track_seconds, &deadline_by_ceiling_);
    shared_.add_call(this);
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    touch();
    if (!ok) {  // the client closed its side (or the call died, or on_tick cancelled it)
      const int why = timed_out_.load();
      finish(why == 0 ? grpc::Status::OK : grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, timeout_message(why)));
      return;
    }
    if (stopping_.load()) {
      finish(unavailable_draining());
      return;
    }
    if (std::chrono::system_clock::now() >= deadline_) {
      finish(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, deadline_message()));
      return;
    }
    if (request_.has_start()) {
      if (planner_) {
        finish(to_grpc_status(invalid_argument("start: sent twice; a Track session has exactly one TrackStart, first")));
        return;
      }
      auto s = setup(request_.start());
      if (!s) {
        finish(to_grpc_status(s.error()));
        return;
      }
      started_ = true;
      StartRead(&request_);
      return;
    }
    if (!request_.has_goal()) {
      finish(to_grpc_status(invalid_argument(fmt::format("message {}: set start or goal", messages_))));
      return;
    }
    if (!planner_) {
      finish(to_grpc_status(invalid_argument("goal: the first message of a Track session must be start (TrackStart)")));
      return;
    }
    auto s = step(request_.goal());
    if (!s) {
      finish(to_grpc_status(s.error()));
      return;
    }
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) {
      finish(grpc::Status(grpc::StatusCode::CANCELLED, "client went away"));
      return;
    }
    touch();
    StartRead(&request_);
  }

  void OnDone() override {
    shared_.remove_call(this);
    slot_.release();
    shared_.release();
    const double ms = ms_since(t0_);
    spdlog::info("Track peer={} robot={} id={} steps={} duration_ms={:.1f} position_rmse_m={:.3g} status={}", peer_,
                 log_safe(robot_), log_safe(request_id_), goals_, ms,
                 goals_ > 0 ? std::sqrt(sum_sq_position_ / static_cast<double>(goals_)) : 0.0, status_text(final_));
    delete this;
  }

  void stop_for_shutdown() override {
    stopping_ = true;
    ctx_->TryCancel();
  }

  /// A session idle past its deadline is cancelled here (a read may be pending, so Finish
  /// cannot be called from this thread); one that sends a goal late gets DEADLINE_EXCEEDED.
  void on_tick(std::chrono::system_clock::time_point now) override {
    check_timeouts();
    if (now < deadline_ || expired_.exchange(true)) return;
    spdlog::info("Track peer={} id={}: {}; cancelling the session", peer_, log_safe(request_id_), deadline_message());
    ctx_->TryCancel();
  }

 private:
  static constexpr int kStartTimeout = 1, kIdleTimeout = 2;

  void touch() { last_activity_ = Clock::now().time_since_epoch().count(); }

  /// --track-start-timeout-seconds and --track-idle-timeout-seconds, from on_tick: the session is
  /// cancelled (the client sees CANCELLED; the log says why) and its slot freed.
  void check_timeouts() {
    const auto& c = shared_.config;
    const auto now = Clock::now();
    int why = 0;
    if (!started_.load()) {
      if (now - t0_ >= std::chrono::duration<double>(c.track_start_timeout_seconds)) why = kStartTimeout;
    } else if (c.track_idle_timeout_seconds > 0.0) {
      const Clock::time_point last{Clock::duration(last_activity_.load())};
      if (now - last >= std::chrono::duration<double>(c.track_idle_timeout_seconds)) why = kIdleTimeout;
    }
    int none = 0;
    if (why == 0 || !timed_out_.compare_exchange_strong(none, why)) return;
    spdlog::info("Track peer={}: {}; cancelling the session", peer_, timeout_message(why));
    ctx_->TryCancel();
  }

  std::string timeout_message(int why) const {
    return why == kStartTimeout
               ? fmt::format("no TrackStart within {} s of opening the session (--track-start-timeout-seconds)",
                             shared_.config.track_start_timeout_seconds)
               : fmt::format("no goal for {} s (--track-idle-timeout-seconds)", shared_.config.track_idle_timeout_seconds);
  }

  Status setup(const v1::TrackStart& start) {
    ++messages_;
    auto setup = prepare_track(*shared_.repo, start);
    if (!setup) return std::move(setup).error();
    robot_ = setup->robot;
    request_id_ = setup->request_id;
    auto planner = optim::StepPlanner::create(setup->model, setup->options, setup->start);
    if (!planner) return convert::prefix_error(std::move(planner).error(), "start");
    planner_.emplace(std::move(planner).value());
    return Status::Ok();
  }

  /// Solves one goal (checked by prepare_track_goal) and puts its step in response_.
  Status step(const v1::TrackGoal& goal) {
    ++messages_;
    auto next = prepare_track_goal(goal, goals_, last_t_, planner_->options().dt, planner_->model());
    if (!next) return std::move(next).error();
    if (next->measured) {
      if (auto s = planner_->set_measured_state(*next->measured); !s) {
        return convert::prefix_error(s.error(), next->field + ".measured", "measured");
      }
    }
    const optim::StepResult r = planner_->step(next->goal, next->t, next->dt);
    shared_.steps_total.fetch_add(1, std::memory_order_relaxed);
    sum_sq_position_ += r.position_error * r.position_error;
    last_t_ = next->t;
    ++goals_;
    response_.Clear();
    convert::to_proto(r, response_.mutable_step());
    return Status::Ok();
  }

  std::string deadline_message() const {
    return deadline_by_ceiling_ ? fmt::format("deadline exceeded after {} goals: the server's ceiling for a Track "
                                              "session is {} s (--max-track-seconds)",
                                              goals_, shared_.config.max_track_seconds)
                                : fmt::format("deadline exceeded after {} goals", goals_);
  }

  void finish(grpc::Status status) {
    final_ = status;
    slot_.release();
    Finish(std::move(status));
  }

  Shared& shared_;
  Slot slot_{shared_};
  grpc::CallbackServerContext* ctx_;
  Clock::time_point t0_;
  std::string peer_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> expired_{false};
  std::atomic<bool> started_{false};               // TrackStart accepted
  std::atomic<int> timed_out_{0};                  // kStartTimeout / kIdleTimeout once on_tick ends it
  std::atomic<Clock::rep> last_activity_{Clock::now().time_since_epoch().count()};
  std::chrono::system_clock::time_point deadline_;
  bool deadline_by_ceiling_ = false;
  // Touched only by the reactions, which the library runs one at a time (one op outstanding).
  v1::TrackRequest request_;
  v1::TrackResponse response_;
  std::optional<optim::StepPlanner> planner_;
  std::string robot_ = "-", request_id_;
  std::size_t goals_ = 0, messages_ = 0;
  double last_t_ = 0.0;
  double sum_sq_position_ = 0.0;
  grpc::Status final_;
};

// ---------------------------------------------------------------------------------------------
// The service
// ---------------------------------------------------------------------------------------------

class PlannerServiceImpl final : public v1::PlannerService::CallbackService {
 public:
  explicit PlannerServiceImpl(Shared& shared) : shared_(shared) {}

  grpc::ServerUnaryReactor* ListRobots(grpc::CallbackServerContext* ctx, const v1::ListRobotsRequest*,
                                       v1::ListRobotsResponse* resp) override {
    const auto t0 = begin(ctx);
    if (auto a = shared_.auth.check(*ctx, "ListRobots"); !a)
      return finish_unary(ctx, "ListRobots", "-", t0, to_grpc_status(a));
    if (shared_.draining) return finish_unary(ctx, "ListRobots", "-", t0, unavailable_draining());
    for (const auto& e : shared_.repo->list()) *resp->add_robots() = convert::robot_info(*e.model, e.builtin);
    return finish_unary(ctx, "ListRobots", "-", t0, grpc::Status::OK);
  }

  grpc::ServerUnaryReactor* GetRobot(grpc::CallbackServerContext* ctx, const v1::GetRobotRequest* req,
                                     v1::GetRobotResponse* resp) override {
    const auto t0 = begin(ctx);
    if (auto a = shared_.auth.check(*ctx, "GetRobot"); !a)
      return finish_unary(ctx, "GetRobot", "-", t0, to_grpc_status(a));
    if (shared_.draining) return finish_unary(ctx, "GetRobot", req->name(), t0, unavailable_draining());
    if (auto s = convert::validate_model_name(req->name(), "name"); !s) {
      return finish_unary(ctx, "GetRobot", req->name(), t0, to_grpc_status(s.error()));
    }
    auto e = shared_.repo->get(req->name());
    if (!e) {
      return finish_unary(ctx, "GetRobot", req->name(), t0, to_grpc_status(not_found_robot(req->name(), "name")));
    }
    *resp->mutable_model() = convert::to_proto(*e->model);
    resp->set_builtin(e->builtin);
    return finish_unary(ctx, "GetRobot", req->name(), t0, grpc::Status::OK);
  }

  grpc::ServerUnaryReactor* PutRobot(grpc::CallbackServerContext* ctx, const v1::PutRobotRequest* req,
                                     v1::PutRobotResponse* resp) override {
    const auto t0 = begin(ctx);
    std::string label = "-";
    if (auto a = shared_.auth.check(*ctx, "PutRobot"); !a)
      return finish_unary(ctx, "PutRobot", label, t0, to_grpc_status(a));
    if (shared_.draining) return finish_unary(ctx, "PutRobot", label, t0, unavailable_draining());
    auto shared_model = model_from_put_request(*req, &label);
    if (!shared_model) return finish_unary(ctx, "PutRobot", label, t0, to_grpc_status(shared_model.error()));
    auto created = shared_.repo->put(*shared_model);
    if (!created) {
      if (created.error().code != Code::kFailedPrecondition || created.error().message.find("built-in") == std::string::npos) {
        spdlog::error("PutRobot '{}': could not persist the model: {}", log_safe(label),
                      log_safe(created.error().message, 512));
      }
      return finish_unary(ctx, "PutRobot", label, t0, to_grpc_status(created.error()));
    }
    *resp->mutable_model() = convert::to_proto(**shared_model);
    resp->set_created(*created);
    return finish_unary(ctx, "PutRobot", label, t0, grpc::Status::OK);
  }

  grpc::ServerUnaryReactor* DeleteRobot(grpc::CallbackServerContext* ctx, const v1::DeleteRobotRequest* req,
                                        v1::DeleteRobotResponse*) override {
    const auto t0 = begin(ctx);
    if (auto a = shared_.auth.check(*ctx, "DeleteRobot"); !a)
      return finish_unary(ctx, "DeleteRobot", "-", t0, to_grpc_status(a));
    if (shared_.draining) return finish_unary(ctx, "DeleteRobot", req->name(), t0, unavailable_draining());
    if (auto s = convert::validate_model_name(req->name(), "name"); !s) {
      return finish_unary(ctx, "DeleteRobot", req->name(), t0, to_grpc_status(s.error()));
    }
    auto s = shared_.repo->remove(req->name());
    if (!s && s.error().code != Code::kNotFound && s.error().code != Code::kFailedPrecondition) {
      spdlog::error("DeleteRobot '{}': {}", log_safe(req->name()), log_safe(s.error().message, 512));
    }
    return finish_unary(ctx, "DeleteRobot", req->name(), t0, to_grpc_status(s));
  }

  grpc::ServerWriteReactor<v1::PlanResponse>* Plan(grpc::CallbackServerContext* ctx,
                                                   const v1::PlanRequest* req) override {
    const auto t0 = begin(ctx);
    // A call refused before its request is looked at logs the refusal, not the request's fields.
    bool show_request = false;
    const auto refuse = [&](grpc::Status status) -> grpc::ServerWriteReactor<v1::PlanResponse>* {
      spdlog::info("Plan peer={} robot={} id={} steps=0 duration_ms={:.1f} status={}", ctx->peer(),
                   !show_request      ? "-"
                   : req->has_model() ? log_safe(req->model().name()) + " (inline)"
                                      : log_safe(req->robot_name()),
                   show_request ? log_safe(req->request_id()) : "-", ms_since(t0), status_text(status));
      return new Refusal<grpc::ServerWriteReactor<v1::PlanResponse>>(std::move(status));
    };
    if (auto a = shared_.auth.check(*ctx, "Plan"); !a) return refuse(to_grpc_status(a));
    if (shared_.draining) return refuse(unavailable_draining());
    if (!shared_.try_acquire()) {
      return refuse({grpc::StatusCode::RESOURCE_EXHAUSTED,
                     fmt::format("server busy: {} Plan/Track calls in progress (limit {}); retry later",
                                 shared_.config.max_concurrent_plans, shared_.config.max_concurrent_plans)});
    }
    show_request = true;
    auto job = prepare_plan(*shared_.repo, shared_.config.max_path_length, *req);
    if (!job) {
      shared_.abandon();
      return refuse(to_grpc_status(job.error()));
    }
    const std::size_t bytes = plan_bytes(*job);
    if (!shared_.try_reserve(bytes)) {
      shared_.abandon();
      return refuse({grpc::StatusCode::RESOURCE_EXHAUSTED,
                     fmt::format("server busy: this plan needs about {} MiB of the {} MiB that plans in progress may "
                                 "hold (--max-inflight-bytes), {} MiB in use; retry later or send a shorter path",
                                 bytes >> 20, shared_.config.max_inflight_bytes >> 20,
                                 shared_.inflight_bytes.load() >> 20)});
    }
    auto planner = optim::StepPlanner::create(job->model, job->options, job->start);
    if (!planner) {
      shared_.unreserve(bytes);
      shared_.abandon();
      return refuse(to_grpc_status(planner.error()));
    }
    // The request's poses now live in job->path: its memory goes back now, not when the call ends
    // (a 100 000-pose request holds more than its path). Nothing reads *req after this.
    v1::PlanRequest().Swap(const_cast<v1::PlanRequest*>(req));
    return new PlanReactor(shared_, ctx, std::move(job).value(), std::move(planner).value(), t0, bytes);
  }

  grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* Track(grpc::CallbackServerContext* ctx) override {
    const auto t0 = begin(ctx);
    using TrackRefusal = Refusal<grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>>;
    const auto refuse = [&](grpc::Status status) {
      spdlog::info("Track peer={} steps=0 duration_ms={:.1f} status={}", ctx->peer(), ms_since(t0), status_text(status));
      return new TrackRefusal(std::move(status));
    };
    if (auto a = shared_.auth.check(*ctx, "Track"); !a) return refuse(to_grpc_status(a));
    if (shared_.draining) return refuse(unavailable_draining());
    if (!shared_.try_acquire()) {
      return refuse({grpc::StatusCode::RESOURCE_EXHAUSTED,
                     fmt::format("server busy: Plan/Track calls at the limit of {}; retry later",
                                 shared_.config.max_concurrent_plans)});
    }
    return new TrackReactor(shared_, ctx, t0);
  }

 private:
  Clock::time_point begin(grpc::CallbackServerContext* ctx) {
    ctx->AddInitialMetadata(kReplicaMetadataKey, shared_.config.replica_id);
    return Clock::now();
  }

  grpc::ServerUnaryReactor* finish_unary(grpc::CallbackServerContext* ctx, std::string_view method,
                                         std::string_view robot, Clock::time_point t0, grpc::Status status) {
    spdlog::info("{} peer={} robot={} duration_ms={:.2f} status={}", method, ctx->peer(),
                 robot.empty() ? "-" : log_safe(robot), ms_since(t0), status_text(status));
    auto* r = ctx->DefaultReactor();
    r->Finish(std::move(status));
    return r;
  }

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
/// built-in grpc.health.v1 service and reflection); slithers.v1 handlers add it themselves.
class ReplicaMetadataInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit ReplicaMetadataInterceptor(const std::string& replica_id) : replica_id_(replica_id) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      auto* md = methods->GetSendInitialMetadata();
      if (md != nullptr && md->find(kReplicaMetadataKey) == md->end()) md->emplace(kReplicaMetadataKey, replica_id_);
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

}  // namespace

struct Server::Impl {
  Shared shared;
  std::unique_ptr<PlannerServiceImpl> service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
  std::mutex shutdown_mu;
  bool stopped = false;
  std::thread watchdog;  ///< calls on_tick of every call once a second

  void run_watchdog() {
    std::unique_lock l(shared.mu);
    while (!shared.idle_cv.wait_for(l, std::chrono::seconds(1), [&] { return shared.watchdog_stop; })) {
      const auto now = std::chrono::system_clock::now();
      for (auto* c : shared.calls) c->on_tick(now);
    }
  }
};

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { shutdown(std::chrono::milliseconds(0)); }

Result<std::unique_ptr<Server>> Server::start(const ServerConfig& config) {
  if (auto s = validate(config); !s) return s.error();
  auto impl = std::make_unique<Impl>();
  impl->shared.config = config;
  if (impl->shared.config.replica_id.empty()) impl->shared.config.replica_id = host_name();
  spdlog::set_level(parse_level(config.log_level));
  // Security (security.hpp): TLS files and tokens are read here, once.
  auto credentials = make_server_credentials(config);
  if (!credentials) return std::move(credentials).error();
  auto auth = Authorizer::create(config);
  if (!auth) return std::move(auth).error();
  impl->shared.auth = std::move(auth).value();
  RepositoryLimits limits;
  limits.max_model_bytes = config.max_model_bytes;
  limits.max_models = static_cast<std::size_t>(config.max_models);
  limits.max_repository_bytes = config.max_repository_bytes;
  auto repo = ModelRepository::open(config.model_dir, limits);
  if (!repo) return std::move(repo).error();
  impl->shared.repo = std::move(repo).value();
  if (config.model_dir.empty()) {
    spdlog::warn("no model repository directory (--model-dir): hosted models live in memory only");
  }

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  impl->service = std::make_unique<PlannerServiceImpl>(impl->shared);
  grpc::ServerBuilder builder;
  builder.AddListeningPort(config.listen, *credentials, &impl->port);
  builder.RegisterService(impl->service.get());
  builder.SetMaxReceiveMessageSize(config.max_message_bytes);
  builder.SetMaxSendMessageSize(config.max_message_bytes);
  apply_limits(config, builder);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<ReplicaMetadataInterceptorFactory>(impl->shared.config.replica_id));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  impl->server = builder.BuildAndStart();
  if (!impl->server || impl->port == 0) {
    const auto colon = config.listen.rfind(':');
    return Error{Code::kUnavailable,
                 fmt::format("--listen: cannot listen on '{}' (port {}): the port is in use (another "
                             "slithers-server still running?), not permitted, or the address is not local",
                             config.listen, colon == std::string::npos ? config.listen : config.listen.substr(colon + 1))};
  }
  impl->watchdog = std::thread([p = impl.get()] { p->run_watchdog(); });
  auto* health = impl->server->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus(kHealthServiceName, true);
  spdlog::info("slithers-server listening on {} (port {}), replica {}, {} models hosted, model dir '{}' ({})",
               config.listen, impl->port, impl->shared.config.replica_id, impl->shared.repo->list().size(),
               config.model_dir, transport_description(config));
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

int Server::port() const { return impl_->port; }
const ServerConfig& Server::config() const { return impl_->shared.config; }
ModelRepository& Server::models() { return *impl_->shared.repo; }
bool Server::shutting_down() const { return impl_->shared.draining.load(); }
int Server::active_calls() const { return impl_->shared.active.load(); }
std::uint64_t Server::steps_solved() const { return impl_->shared.steps_total.load(); }

bool Server::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock l(impl_->shared.mu);
  return impl_->shared.idle_cv.wait_for(l, timeout, [&] { return impl_->shared.active.load() == 0; });
}

void Server::shutdown() {
  shutdown(std::chrono::milliseconds(static_cast<long long>(impl_->shared.config.grace_seconds * 1000.0)));
}

void Server::shutdown(std::chrono::milliseconds grace) {
  std::lock_guard guard(impl_->shutdown_mu);
  if (impl_->stopped) return;
  Shared& sh = impl_->shared;
  sh.draining = true;
  auto* health = impl_->server->GetHealthCheckService();
  health->SetServingStatus(kHealthServiceName, false);
  health->SetServingStatus(false);
  spdlog::info("shutting down: health NOT_SERVING, refusing new calls, {} in flight, grace {} ms", sh.active.load(),
               grace.count());
  {
    std::unique_lock l(sh.mu);
    if (!sh.idle_cv.wait_for(l, grace, [&] { return sh.active.load() == 0; })) {
      spdlog::warn("shutdown: grace period over, stopping {} calls in flight", sh.calls.size());
      for (auto* c : sh.calls) c->stop_for_shutdown();
      sh.idle_cv.wait_for(l, std::chrono::seconds(1), [&] { return sh.calls.empty(); });
    }
  }
  // Cancels whatever is left after one more second.
  impl_->server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  {
    std::unique_lock l(sh.mu);
    sh.idle_cv.wait_for(l, std::chrono::seconds(5), [&] { return sh.calls.empty(); });
  }
  impl_->server->Wait();
  {
    std::lock_guard l(sh.mu);
    sh.watchdog_stop = true;
    sh.idle_cv.notify_all();
  }
  if (impl_->watchdog.joinable()) impl_->watchdog.join();
  impl_->stopped = true;
  spdlog::info("server stopped");
}

}  // namespace slithers::server
