#pragma once
/// @file reaction_order.hpp
/// gRPC's promise that a reactor's OnDone runs after every other reaction of the call has
/// returned, stated to ThreadSanitizer (private to server/src; no code outside TSan builds).
///
/// gRPC keeps that promise with a reference count in its inline headers, which TSan sees, and
/// then hands OnDone to an executor thread inside Debian's libgrpc, which TSan does not see
/// (tests/tsan/grpc_happens_before.cpp covers the hand-overs it can interpose). Without this,
/// TSan reported OnDone's `delete this` as racing with the Finish that an earlier reaction made
/// on another thread (Track: OnReadDone -> Finish, OnDone on an executor thread).
///
/// Each reaction (and a constructor that starts an operation) holds a ReactionScope, which
/// releases on the reactor when the reaction returns; OnDone begins with after_all_reactions(),
/// which acquires on it. Nothing else is ordered: two reactions that may run at once (a Plan's
/// OnWriteDone and OnCancel) still synchronise through their own mutex, which TSan checks.

#if defined(__SANITIZE_THREAD__)
#define SLITHERS_TSAN_ANNOTATE 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SLITHERS_TSAN_ANNOTATE 1
#endif
#endif

#ifdef SLITHERS_TSAN_ANNOTATE
extern "C" {
void __tsan_acquire(void* addr);
void __tsan_release(void* addr);
}
#endif

namespace slithers::server {

/// Held for the extent of one reaction of `reactor` (its first statement).
class ReactionScope {
 public:
  explicit ReactionScope([[maybe_unused]] void* reactor) {
#ifdef SLITHERS_TSAN_ANNOTATE
    reactor_ = reactor;
#endif
  }
  ~ReactionScope() {
#ifdef SLITHERS_TSAN_ANNOTATE
    __tsan_release(reactor_);
#endif
  }
  ReactionScope(const ReactionScope&) = delete;
  ReactionScope& operator=(const ReactionScope&) = delete;

 private:
#ifdef SLITHERS_TSAN_ANNOTATE
  void* reactor_ = nullptr;
#endif
};

/// The first statement of `reactor`'s OnDone: every ReactionScope of it has ended.
inline void after_all_reactions([[maybe_unused]] void* reactor) {
#ifdef SLITHERS_TSAN_ANNOTATE
  __tsan_acquire(reactor);
#endif
}

}  // namespace slithers::server
