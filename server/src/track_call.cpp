#include "track_call.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>
#include <utility>

#include "slithers/convert/convert.hpp"
#include "slithers/convert/status.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/requests.hpp"
#include "reaction_order.hpp"

namespace slithers::server {
namespace {

class TrackReactor final : public grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>,
                           public StoppableCall {
 public:
  TrackReactor(Shared& shared, grpc::CallbackServerContext* ctx, Clock::time_point t0)
      : shared_(shared), ctx_(ctx), t0_(t0), peer_(ctx->peer()) {
    const ReactionScope reaction(this);
    deadline_ = call_deadline(*ctx_, shared_.config.max_track_seconds, &deadline_by_ceiling_);
    shared_.admission.add_call(this);
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    const ReactionScope reaction(this);
    touch();
    if (!ok) {  // the client closed its side (or the call died, or on_tick cancelled it)
      const int why = timed_out_.load();
      finish(why == 0 ? Status::Ok() : Status(Error{Code::kDeadlineExceeded, timeout_message(why)}));
      return;
    }
    if (stopping_.load()) {
      finish(draining_error());
      return;
    }
    if (std::chrono::system_clock::now() >= deadline_) {
      finish(Error{Code::kDeadlineExceeded, deadline_message()});
      return;
    }
    if (request_.has_start()) {
      if (planner_) {
        finish(invalid_argument("start: sent twice; a Track session has exactly one TrackStart, first"));
        return;
      }
      if (auto s = setup(request_.start()); !s) {
        finish(s);
        return;
      }
      started_ = true;
      StartRead(&request_);
      return;
    }
    if (!request_.has_goal()) {
      finish(invalid_argument(fmt::format("message {}: set start or goal", messages_)));
      return;
    }
    if (!planner_) {
      finish(invalid_argument("goal: the first message of a Track session must be start (TrackStart)"));
      return;
    }
    if (auto s = step(request_.goal()); !s) {
      finish(s);
      return;
    }
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    const ReactionScope reaction(this);
    if (!ok) {
      finish(Error{Code::kCancelled, "client went away"});
      return;
    }
    touch();
    StartRead(&request_);
  }

  void OnDone() override {
    after_all_reactions(this);
    shared_.admission.remove_call(this);
    slot_.release();
    shared_.admission.release();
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
    std::string id, message;
    {
      std::lock_guard l(watched_mu_);
      id = log_safe(request_id_);
      message = deadline_message();
    }
    spdlog::info("Track peer={} id={}: {}; cancelling the session", peer_, id, message);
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
    {
      std::lock_guard l(watched_mu_);
      request_id_ = setup->request_id;
    }
    auto planner = optim::StepPlanner::create(setup->model, setup->options, setup->start);
    if (!planner) return within(std::move(planner).error(), "start");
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
        return within(s.error(), next->field);
      }
    }
    const optim::StepResult r = planner_->step(next->goal, next->t, next->dt, next->preview);
    shared_.steps_total.fetch_add(1, std::memory_order_relaxed);
    sum_sq_position_ += r.position_error * r.position_error;
    last_t_ = next->t;
    {
      std::lock_guard l(watched_mu_);
      ++goals_;
    }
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

  void finish(Status status) {
    final_ = std::move(status);
    slot_.release();
    Finish(convert::to_grpc_status(final_));
  }

  Shared& shared_;
  Slot slot_{shared_.admission};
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
  std::string robot_ = "-";
  // Also read by on_tick on the watchdog thread: written under watched_mu_, which on_tick holds.
  std::mutex watched_mu_;
  std::string request_id_;
  std::size_t goals_ = 0;
  std::size_t messages_ = 0;
  double last_t_ = 0.0;
  double sum_sq_position_ = 0.0;
  Status final_;
};

}  // namespace

grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* track_call(Shared& shared,
                                                                         grpc::CallbackServerContext* ctx) {
  const auto t0 = begin_call(shared, ctx);
  const auto refuse = [&](const Status& status) {
    spdlog::info("Track peer={} steps=0 duration_ms={:.1f} status={}", ctx->peer(), ms_since(t0), status_text(status));
    return new Refusal<grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>>(status);
  };
  if (auto a = admit(shared, *ctx, "Track"); !a) return refuse(a);
  if (!shared.admission.try_acquire()) {
    return refuse(Error{Code::kResourceExhausted, fmt::format("server busy: Plan/Track calls at the limit of {}; retry later",
                                                              shared.config.max_concurrent_plans)});
  }
  return new TrackReactor(shared, ctx, t0);
}

}  // namespace slithers::server
