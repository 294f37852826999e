// ThreadSanitizer builds only (SLITHERS_TSAN; cmake/SlithersSanitizers.cmake links this into every
// executable): the synchronisation of Debian's gRPC and Abseil, made visible to TSan.
//
// TSan orders two accesses only through synchronisation it sees: instrumented atomics and the
// libc functions it intercepts (pthread, fds). Debian's libgrpc, libgrpc++ and libabsl are not
// instrumented, and they hand work between threads with absl::Mutex and their completion queue.
// Without help TSan reports a race in every reactor: a message built before StartWrite and
// cleared in OnWriteDone on another thread, a reactor deleted in OnDone on an executor thread,
// gRPC's own op sets. Here the executable interposes the functions that do that handing over
// (libgrpc, libgrpc++, libgpr and the inline code of grpcpp call them through the PLT, so these
// definitions win), calls the real one (dlsym RTLD_NEXT) and tells TSan what it guarantees:
//   absl::Mutex::Lock/TryLock ... Unlock   acquire ... release on the mutex (happens-before only:
//                                          TSan does not check these mutexes for lock order)
//   absl::CondVar::Wait*                   the mutex is released during the wait
//   grpc_call_start_batch, request_call,   release on the tag when an operation starts ...
//   shutdown_and_notify, watch_connectivity
//   grpc_completion_queue_next/pluck       ... acquire on the tag when the queue hands it out
// gRPC's lock-free queues (atomics) remain invisible; what crosses them reaches our code through
// the two above. No other order is invented: our own threads (solver, watchdog, shutdown, tests)
// synchronise with each other and with the reactions through their own mutexes and atomics,
// which TSan checks as usual.
#include <absl/synchronization/mutex.h>
#include <absl/time/time.h>
#include <dlfcn.h>
#include <grpc/grpc.h>

#include <cstdio>
#include <cstdlib>
#include <type_traits>

extern "C" {
void __tsan_acquire(void* addr);
void __tsan_release(void* addr);
}

// The mangled names below name Debian 12's Abseil (inline namespace debian3).
static_assert(std::is_same_v<absl::Mutex, absl::debian3::Mutex>, "update the mangled absl names below");

namespace {

/// The next definition of `name` after this executable's: the library's.
template <class Fn>
Fn real(const char* name) {
  void* sym = ::dlsym(RTLD_NEXT, name);
  if (sym == nullptr) {
    std::fprintf(stderr, "grpc_happens_before: %s not found\n", name);
    std::abort();
  }
  return reinterpret_cast<Fn>(sym);
}

void acquire(const void* addr) {
  if (addr != nullptr) __tsan_acquire(const_cast<void*>(addr));
}

void release(const void* addr) {
  if (addr != nullptr) __tsan_release(const_cast<void*>(addr));
}

void acquire_if_complete(const grpc_event& ev) {
  if (ev.type == GRPC_OP_COMPLETE) acquire(ev.tag);
}

}  // namespace

// ----- Abseil (gRPC's mutexes: grpc_core::Mutex, grpc::internal::Mutex, gpr_mu are absl::Mutex) -----

void absl::Mutex::Lock() {
  static const auto real_lock = real<void (*)(Mutex*)>("_ZN4absl7debian35Mutex4LockEv");
  real_lock(this);
  acquire(this);
}

bool absl::Mutex::TryLock() {
  static const auto real_try_lock = real<bool (*)(Mutex*)>("_ZN4absl7debian35Mutex7TryLockEv");
  const bool locked = real_try_lock(this);
  if (locked) acquire(this);
  return locked;
}

void absl::Mutex::Unlock() {
  static const auto real_unlock = real<void (*)(Mutex*)>("_ZN4absl7debian35Mutex6UnlockEv");
  release(this);
  real_unlock(this);
}

void absl::CondVar::Wait(Mutex* mu) {
  static const auto real_wait = real<void (*)(CondVar*, Mutex*)>("_ZN4absl7debian37CondVar4WaitEPNS0_5MutexE");
  release(mu);
  real_wait(this, mu);
  acquire(mu);
}

namespace {

/// CondVar::WaitWithTimeout (Limit = Duration) or WaitWithDeadline (Limit = Time), `name` mangled.
template <class Limit>
bool timed_wait(const char* name, absl::CondVar* cv, absl::Mutex* mu, Limit limit) {
  static const auto real_wait = real<bool (*)(absl::CondVar*, absl::Mutex*, Limit)>(name);
  release(mu);
  const bool timed_out = real_wait(cv, mu, limit);
  acquire(mu);
  return timed_out;
}

}  // namespace

bool absl::CondVar::WaitWithTimeout(Mutex* mu, absl::Duration timeout) {
  return timed_wait("_ZN4absl7debian37CondVar15WaitWithTimeoutEPNS0_5MutexENS0_8DurationE", this, mu, timeout);
}

bool absl::CondVar::WaitWithDeadline(Mutex* mu, absl::Time deadline) {
  return timed_wait("_ZN4absl7debian37CondVar16WaitWithDeadlineEPNS0_5MutexENS0_4TimeE", this, mu, deadline);
}

// ----- gRPC's completion queue: an operation's start happens before its completion -----

extern "C" {

grpc_call_error grpc_call_start_batch(grpc_call* call, const grpc_op* ops, size_t nops, void* tag, void* reserved) {
  static const auto real_start = real<decltype(&grpc_call_start_batch)>("grpc_call_start_batch");
  release(tag);
  return real_start(call, ops, nops, tag, reserved);
}

grpc_call_error grpc_server_request_call(grpc_server* server, grpc_call** call, grpc_call_details* details,
                                         grpc_metadata_array* request_metadata, grpc_completion_queue* cq_bound_to_call,
                                         grpc_completion_queue* cq_for_notification, void* tag_new) {
  static const auto real_request = real<decltype(&grpc_server_request_call)>("grpc_server_request_call");
  release(tag_new);
  return real_request(server, call, details, request_metadata, cq_bound_to_call, cq_for_notification, tag_new);
}

grpc_call_error grpc_server_request_registered_call(grpc_server* server, void* registered_method, grpc_call** call,
                                                    gpr_timespec* deadline, grpc_metadata_array* request_metadata,
                                                    grpc_byte_buffer** optional_payload,
                                                    grpc_completion_queue* cq_bound_to_call,
                                                    grpc_completion_queue* cq_for_notification, void* tag_new) {
  static const auto real_request =
      real<decltype(&grpc_server_request_registered_call)>("grpc_server_request_registered_call");
  release(tag_new);
  return real_request(server, registered_method, call, deadline, request_metadata, optional_payload, cq_bound_to_call,
                      cq_for_notification, tag_new);
}

void grpc_server_shutdown_and_notify(grpc_server* server, grpc_completion_queue* cq, void* tag) {
  static const auto real_shutdown = real<decltype(&grpc_server_shutdown_and_notify)>("grpc_server_shutdown_and_notify");
  release(tag);
  real_shutdown(server, cq, tag);
}

void grpc_channel_watch_connectivity_state(grpc_channel* channel, grpc_connectivity_state last_observed_state,
                                           gpr_timespec deadline, grpc_completion_queue* cq, void* tag) {
  static const auto real_watch =
      real<decltype(&grpc_channel_watch_connectivity_state)>("grpc_channel_watch_connectivity_state");
  release(tag);
  real_watch(channel, last_observed_state, deadline, cq, tag);
}

grpc_event grpc_completion_queue_next(grpc_completion_queue* cq, gpr_timespec deadline, void* reserved) {
  static const auto real_next = real<decltype(&grpc_completion_queue_next)>("grpc_completion_queue_next");
  const grpc_event ev = real_next(cq, deadline, reserved);
  acquire_if_complete(ev);
  return ev;
}

grpc_event grpc_completion_queue_pluck(grpc_completion_queue* cq, void* tag, gpr_timespec deadline, void* reserved) {
  static const auto real_pluck = real<decltype(&grpc_completion_queue_pluck)>("grpc_completion_queue_pluck");
  const grpc_event ev = real_pluck(cq, tag, deadline, reserved);
  acquire_if_complete(ev);
  return ev;
}

}  // extern "C"
