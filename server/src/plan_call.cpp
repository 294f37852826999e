#include "plan_call.hpp"

#include <fmt/format.h>
#include <malloc.h>
#include <spdlog/spdlog.h>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "slithers/convert/convert.hpp"
#include "slithers/convert/status.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/requests.hpp"
#include "reaction_order.hpp"

namespace slithers::server {
namespace {

/// A Plan call that held at least this much memory trims the allocator when it ends.
constexpr std::size_t kTrimAfterBytes = 4u << 20;

/// Estimated bytes a Plan call holds (Admission::try_reserve): its path (and the accumulator's
/// per-step data), the queue of solved steps and the message being written. The request itself is
/// released once converted (plan_call()).
constexpr std::size_t kPerPoseBytes = sizeof(path::TimedPose) + 64;
constexpr std::size_t kQueuedStepBytes = 1024;
std::size_t plan_bytes(const PlanJob& job) {
  return job.path.capacity() * kPerPoseBytes + (kPlanQueueCapacity + job.batch) * kQueuedStepBytes;
}

/// Hands glibc's free pages back to the system. Not in sanitizer builds: their allocator replaces
/// glibc's, whose arenas then stay uninitialised until malloc_trim initialises them lazily, and
/// that is not thread-safe (glibc 2.36 marks malloc initialised before it sets up the bins). Under
/// TSan, ClientFaults.KilledClientProcessFreesItsCalls (tests/fault), which ends several Plan
/// calls at once, crashed in mtrim reading a bin that was not set up yet.
void trim_allocator() {
#if !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
  ::malloc_trim(0);
#endif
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
    shared_.admission.add_call(this);
    thread_ = std::thread([this] { run(); });
  }

  void OnWriteDone(bool ok) override {
    const ReactionScope reaction(this);
    {
      std::lock_guard l(mu_);
      write_in_flight_ = false;
      if (!ok && stop_ == Stop::kNone) stop_ = Stop::kClient;
    }
    space_cv_.notify_all();
    pump();
  }

  void OnCancel() override {
    const ReactionScope reaction(this);
    stop(Stop::kClient);
  }

  void OnDone() override {
    after_all_reactions(this);
    if (thread_.joinable()) thread_.join();
    shared_.admission.remove_call(this);
    slot_.release();
    log_done();
    Admission& admission = shared_.admission;
    const std::size_t reserved = reserved_bytes_;
    delete this;
    // The path and the queue are freed now; a large call hands its pages back to the system
    // (glibc keeps freed memory in its arenas otherwise: RSS stayed at 339-524 MB after 16
    // cancelled 100 000-pose plans).
    if (reserved >= kTrimAfterBytes) trim_allocator();
    admission.unreserve(reserved);
    admission.release();
  }

  void stop_for_shutdown() override { stop(Stop::kShutdown); }

 private:
  enum class Stop { kNone, kClient, kShutdown };

  /// The first reason to stop wins; the solver thread and the writer see it.
  void stop(Stop why) {
    {
      std::lock_guard l(mu_);
      if (stop_ == Stop::kNone) stop_ = why;
    }
    space_cv_.notify_all();
    pump();
  }

  /// The solver thread: the core's step loop (optim::run) with this call's checks between steps,
  /// then the final status.
  void run() {
    bool by_ceiling = false;
    const auto deadline = call_deadline(*ctx_, shared_.config.max_plan_seconds, &by_ceiling);
    const std::size_t n = job_.path.size();
    bool deadline_hit = false;
    // Checked before each step: not stopped, deadline not reached. optim::run asks its callback
    // after a step, so the callback's last word is the check for the next one (none after the
    // last step: a plan that solved every step ends OK).
    const auto may_step = [&] {
      if (solved_ == n) return true;
      {
        std::lock_guard l(mu_);
        if (stop_ != Stop::kNone) return false;
      }
      if (std::chrono::system_clock::now() >= deadline) {
        deadline_hit = true;
        return false;
      }
      return true;
    };
    if (may_step()) {
      optim::run(planner_, job_.path, [&](const optim::StepResult& r) {
        shared_.steps_total.fetch_add(1, std::memory_order_relaxed);
        accumulator_.add(r);
        ++solved_;
        v1::StepResult pr;
        convert::to_proto(r, &pr);
        return push(std::move(pr)) && may_step();
      });
    }
    {
      std::lock_guard l(mu_);
      final_ = final_status(n, deadline_hit, by_ceiling);
      producer_done_ = true;
    }
    pump();  // last touch of `this` by this thread
  }

  /// The status the call ends with once the loop stopped (mu_ held); OK fills the summary.
  Status final_status(std::size_t n, bool deadline_hit, bool by_ceiling) {
    if (stop_ == Stop::kClient) {
      return Error{Code::kCancelled, fmt::format("cancelled by the client after {} of {} steps", solved_, n)};
    }
    if (stop_ == Stop::kShutdown) {
      return Error{Code::kUnavailable,
                   fmt::format("server shutting down: plan stopped after {} of {} steps; retry on another replica",
                               solved_, n)};
    }
    if (deadline_hit) {
      return Error{Code::kDeadlineExceeded,
                   by_ceiling ? fmt::format("deadline exceeded after {} of {} steps: the server's ceiling for a Plan "
                                            "call is {} s (--max-plan-seconds)",
                                            solved_, n, shared_.config.max_plan_seconds)
                              : fmt::format("deadline exceeded after {} of {} steps", solved_, n)};
    }
    metrics_ = accumulator_.result();
    summary_msg_.mutable_summary()->CopyFrom(convert::to_proto(*metrics_, solved_));
    summary_msg_.mutable_summary()->set_wall_time_s(ms_since(t0_) / 1000.0);
    summary_msg_.mutable_summary()->set_replica_id(shared_.config.replica_id);
    return Status::Ok();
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
        status = convert::to_grpc_status(final_);
      } else if (!queue_.empty()) {
        fill_response();
        // Coalesce only while another step is already queued, and never on the first write
        // (MEASURED.md: a hinted first write stalled the stream).
        if (writes_started_ > 0 && !queue_.empty()) options.set_buffer_hint();
        ++writes_started_;
        write_in_flight_ = true;
        act = Act::kWrite;
      } else if (producer_done_) {
        finished_ = true;
        status = convert::to_grpc_status(final_);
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

  /// The next message from the queue: one step, or a batch of up to job_.batch (mu_ held).
  void fill_response() {
    response_.Clear();
    if (job_.batch <= 1 || queue_.size() == 1) {
      *response_.mutable_step() = std::move(queue_.front());
      queue_.pop_front();
      return;
    }
    auto* batch = response_.mutable_batch();
    for (std::uint32_t k = 0; k < job_.batch && !queue_.empty(); ++k) {
      *batch->add_steps() = std::move(queue_.front());
      queue_.pop_front();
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
  std::size_t reserved_bytes_;  // of Admission::inflight_bytes, returned in OnDone
  Slot slot_{shared_.admission};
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
  std::uint64_t writes_started_ = 0;       // guarded by mu_
  Status final_;                           // guarded by mu_; set once with producer_done_
  std::optional<metrics::Metrics> metrics_;
  std::size_t solved_ = 0;  // written by the solver thread only; read after producer_done_
  v1::PlanResponse response_;
  v1::PlanResponse summary_msg_;
};

}  // namespace

grpc::ServerWriteReactor<v1::PlanResponse>* plan_call(Shared& shared, grpc::CallbackServerContext* ctx,
                                                      const v1::PlanRequest* req) {
  const auto t0 = begin_call(shared, ctx);
  // A call refused before its request is looked at logs the refusal, not the request's fields.
  bool show_request = false;
  const auto refuse = [&](const Status& status) -> grpc::ServerWriteReactor<v1::PlanResponse>* {
    spdlog::info("Plan peer={} robot={} id={} steps=0 duration_ms={:.1f} status={}", ctx->peer(),
                 !show_request      ? "-"
                 : req->has_model() ? log_safe(req->model().name()) + " (inline)"
                                    : log_safe(req->robot_name()),
                 show_request ? log_safe(req->request_id()) : "-", ms_since(t0), status_text(status));
    return new Refusal<grpc::ServerWriteReactor<v1::PlanResponse>>(status);
  };
  if (auto a = admit(shared, *ctx, "Plan"); !a) return refuse(a);
  Admission& admission = shared.admission;
  const ServerConfig& config = shared.config;
  if (!admission.try_acquire()) {
    return refuse(Error{Code::kResourceExhausted,
                        fmt::format("server busy: {} Plan/Track calls in progress (limit {}); retry later",
                                    config.max_concurrent_plans, config.max_concurrent_plans)});
  }
  show_request = true;
  auto job = prepare_plan(*shared.repo, config.max_path_length, *req);
  if (!job) {
    admission.abandon();
    return refuse(job.error());
  }
  const std::size_t bytes = plan_bytes(*job);
  if (!admission.try_reserve(bytes)) {
    admission.abandon();
    return refuse(Error{Code::kResourceExhausted,
                        fmt::format("server busy: this plan needs about {} MiB of the {} MiB that plans in progress "
                                    "may hold (--max-inflight-bytes), {} MiB in use; retry later or send a shorter "
                                    "path",
                                    bytes >> 20, config.max_inflight_bytes >> 20, admission.inflight_bytes() >> 20)});
  }
  auto planner = optim::StepPlanner::create(job->model, job->options, job->start);
  if (!planner) {
    admission.unreserve(bytes);
    admission.abandon();
    return refuse(planner.error());
  }
  // The request's poses now live in job->path: its memory goes back now, not when the call ends
  // (a 100 000-pose request holds more than its path). Nothing reads *req after this.
  v1::PlanRequest().Swap(const_cast<v1::PlanRequest*>(req));
  return new PlanReactor(shared, ctx, std::move(job).value(), std::move(planner).value(), t0, bytes);
}

}  // namespace slithers::server
