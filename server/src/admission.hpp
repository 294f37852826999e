#pragma once
/// @file admission.hpp
/// What every slithers.v1 call goes through before and after its own work (private to server/src):
/// the replica id in its initial metadata, the token check and draining (admit), the admission
/// slots and in-flight bytes of the Plan and Track calls, the deadline they run under, the list of
/// calls that shutdown stops, and the watchdog that enforces their ceilings.
///
/// Statuses are core Status values here, as in the calls; they become grpc::Status only when a
/// call finishes (convert::to_grpc_status).

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include "slithers/convert/status.hpp"
#include "slithers/core/result.hpp"
#include "slithers/server/config.hpp"
#include "slithers/server/model_repository.hpp"
#include "slithers/server/security.hpp"
#include "reaction_order.hpp"

namespace slithers::server {

using Clock = std::chrono::steady_clock;

/// Milliseconds since `t0`, for log lines.
double ms_since(Clock::time_point t0);

/// A status for a log line: "OK", or "CODE (message)" with the message as the client got it
/// (convert::bounded_status_message), escaped and cut like every client-supplied text (log_safe).
std::string status_text(const Status& status);

/// A Plan or Track call that shutdown can stop.
class StoppableCall {
 public:
  virtual ~StoppableCall() = default;
  virtual void stop_for_shutdown() = 0;
  /// Called about once a second by the watchdog, with the admission lock held: enforce ceilings.
  virtual void on_tick(std::chrono::system_clock::time_point /*now*/) {}
};

/// Admission of the Plan and Track calls and the bookkeeping of shutdown. Thread-safe.
///
/// A slot (--max-concurrent-plans) is held by a call until it has decided its final status: a call
/// frees its slot before its status can reach the client, so a client that calls again at once is
/// never refused by its own finished call. A call stays active until its reactor is gone
/// (active(), wait_idle(), shutdown).
class Admission {
 public:
  /// `max_calls` slots; `max_inflight_bytes` of memory for Plan calls in progress (0: no budget).
  Admission(int max_calls, std::size_t max_inflight_bytes);
  ~Admission();  ///< stops the watchdog
  Admission(const Admission&) = delete;
  Admission& operator=(const Admission&) = delete;

  /// From now on new calls are refused (admit()).
  void start_draining() { draining_ = true; }
  bool draining() const { return draining_.load(); }

  /// A slot and an active call, or false at the limit.
  bool try_acquire();
  /// Frees a slot (Slot does this once per call).
  void release_slot();
  /// Reserves `bytes` of the in-flight budget, or false if they do not fit.
  bool try_reserve(std::size_t bytes);
  void unreserve(std::size_t bytes);
  /// Bytes (estimated) held by Plan calls in progress.
  std::size_t inflight_bytes() const { return inflight_bytes_.load(); }
  /// The call's reactor is gone: it is no longer active.
  void release();
  /// Undoes try_acquire() for a call refused before it got a reactor.
  void abandon();
  /// Plan and Track calls whose reactor is alive.
  int active() const { return active_.load(); }

  /// A call that stop_calls() and the watchdog reach, from its start to its OnDone.
  void add_call(StoppableCall* call);
  void remove_call(StoppableCall* call);

  /// Waits until no call is active or `timeout` passed; true if idle.
  bool wait_idle(std::chrono::milliseconds timeout) const;
  /// Waits up to `grace` for the active calls to end; then stops the rest (stop_for_shutdown) and
  /// waits up to one more second for them to be gone.
  void stop_calls(std::chrono::milliseconds grace);
  /// Waits until every added call is removed or `timeout` passed.
  void wait_calls_gone(std::chrono::milliseconds timeout);

  /// The watchdog: a thread that calls on_tick of every call about once a second until
  /// stop_watchdog() (or the destructor).
  void start_watchdog();
  void stop_watchdog();

 private:
  const int max_calls_;
  const std::size_t max_inflight_bytes_;
  std::atomic<bool> draining_{false};
  std::atomic<int> slots_{0};
  std::atomic<int> active_{0};
  std::atomic<std::size_t> inflight_bytes_{0};
  mutable std::mutex mu_;
  mutable std::condition_variable idle_cv_;
  std::set<StoppableCall*> calls_;  // guarded by mu_
  bool watchdog_stop_ = false;      // guarded by mu_
  std::thread watchdog_;
};

/// State shared by the service and its calls.
struct Shared {
  explicit Shared(ServerConfig server_config)
      : config(std::move(server_config)), admission(config.max_concurrent_plans, config.max_inflight_bytes) {}

  const ServerConfig config;
  std::unique_ptr<ModelRepository> repo;
  Authorizer auth;  // security.hpp: checked first by every slithers.v1 call (admit)
  Admission admission;
  /// Steps solved by every Plan and Track call since start.
  std::atomic<std::uint64_t> steps_total{0};
};

/// The admission slot of one call, freed once: when the call decides its final status, or at the
/// latest in OnDone.
class Slot {
 public:
  explicit Slot(Admission& admission) : admission_(admission) {}
  void release() {
    if (!released_.exchange(true)) admission_.release_slot();
  }

 private:
  Admission& admission_;
  std::atomic<bool> released_{false};
};

/// The first thing every slithers.v1 call does: puts the replica id in its initial metadata
/// (convert::kReplicaMetadataKey). Returns the time the call began.
Clock::time_point begin_call(const Shared& shared, grpc::CallbackServerContext* ctx);

/// Whether a call of `method` may proceed: the token check (Authorizer::check), then draining
/// (UNAVAILABLE, draining_error()). Plan and Track then take a slot (Admission::try_acquire).
Status admit(const Shared& shared, const grpc::CallbackServerContext& ctx, std::string_view method);

/// UNAVAILABLE "server is shutting down; retry on another replica".
Error draining_error();

/// The deadline a call runs under: the client's, or `ceiling_s` after the call began when that
/// is earlier (ceiling 0: the client's only). `*by_ceiling` tells which one binds.
std::chrono::system_clock::time_point call_deadline(const grpc::CallbackServerContext& ctx, double ceiling_s,
                                                    bool* by_ceiling);

/// A streaming call refused up front: finishes with `status` and deletes itself.
template <class Base>
class Refusal final : public Base {
 public:
  explicit Refusal(const Status& status) {
    const ReactionScope reaction(this);
    this->Finish(convert::to_grpc_status(status));
  }
  void OnDone() override {
    after_all_reactions(this);
    delete this;
  }
};

}  // namespace slithers::server
