#include "admission.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "slithers/convert/protocol.hpp"
#include "slithers/server/logging.hpp"

namespace slithers::server {

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

std::string status_text(const Status& status) {
  if (status.ok()) return "OK";
  // Messages quote client fields (names): escaped and cut like them.
  return fmt::format("{} ({})", code_name(status.error().code),
                     log_safe(convert::bounded_status_message(status.error().message), 512));
}

// ----- Admission -----

Admission::Admission(int max_calls, std::size_t max_inflight_bytes)
    : max_calls_(max_calls), max_inflight_bytes_(max_inflight_bytes) {}

Admission::~Admission() { stop_watchdog(); }

bool Admission::try_acquire() {
  if (slots_.fetch_add(1) >= max_calls_) {
    slots_.fetch_sub(1);
    return false;
  }
  active_.fetch_add(1);
  return true;
}

void Admission::release_slot() { slots_.fetch_sub(1); }

bool Admission::try_reserve(std::size_t bytes) {
  const std::size_t budget = max_inflight_bytes_;
  std::size_t cur = inflight_bytes_.load();
  do {
    if (budget > 0 && (bytes > budget || cur > budget - bytes)) return false;
  } while (!inflight_bytes_.compare_exchange_weak(cur, cur + bytes));
  return true;
}

void Admission::unreserve(std::size_t bytes) { inflight_bytes_.fetch_sub(bytes); }

void Admission::release() {
  active_.fetch_sub(1);
  std::lock_guard l(mu_);
  idle_cv_.notify_all();
}

void Admission::abandon() {
  release_slot();
  release();
}

void Admission::add_call(StoppableCall* call) {
  std::lock_guard l(mu_);
  calls_.insert(call);
}

void Admission::remove_call(StoppableCall* call) {
  std::lock_guard l(mu_);
  calls_.erase(call);
  idle_cv_.notify_all();
}

bool Admission::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock l(mu_);
  return idle_cv_.wait_for(l, timeout, [&] { return active_.load() == 0; });
}

void Admission::stop_calls(std::chrono::milliseconds grace) {
  std::unique_lock l(mu_);
  if (idle_cv_.wait_for(l, grace, [&] { return active_.load() == 0; })) return;
  spdlog::warn("shutdown: grace period over, stopping {} calls in flight", calls_.size());
  for (auto* c : calls_) c->stop_for_shutdown();
  idle_cv_.wait_for(l, std::chrono::seconds(1), [&] { return calls_.empty(); });
}

void Admission::wait_calls_gone(std::chrono::milliseconds timeout) {
  std::unique_lock l(mu_);
  idle_cv_.wait_for(l, timeout, [&] { return calls_.empty(); });
}

void Admission::start_watchdog() {
  watchdog_ = std::thread([this] {
    std::unique_lock l(mu_);
    while (!idle_cv_.wait_for(l, std::chrono::seconds(1), [&] { return watchdog_stop_; })) {
      const auto now = std::chrono::system_clock::now();
      for (auto* c : calls_) c->on_tick(now);
    }
  });
}

void Admission::stop_watchdog() {
  {
    std::lock_guard l(mu_);
    watchdog_stop_ = true;
    idle_cv_.notify_all();
  }
  if (watchdog_.joinable()) watchdog_.join();
}

// ----- every call -----

Clock::time_point begin_call(const Shared& shared, grpc::CallbackServerContext* ctx) {
  ctx->AddInitialMetadata(convert::kReplicaMetadataKey, shared.config.replica_id);
  return Clock::now();
}

Status admit(const Shared& shared, const grpc::CallbackServerContext& ctx, std::string_view method) {
  if (auto a = shared.auth.check(ctx, method); !a) return a;
  if (shared.admission.draining()) return draining_error();
  return Status::Ok();
}

Error draining_error() { return Error{Code::kUnavailable, "server is shutting down; retry on another replica"}; }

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

}  // namespace slithers::server
