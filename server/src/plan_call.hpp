#pragma once
/// @file plan_call.hpp
/// The Plan call (private to server/src): admission, request checks (prepare_plan), then one
/// solver thread that drives the core's step loop (optim::run, the loop of optim::plan too) and
/// feeds a bounded queue drained by the callback writer (MEASURED.md: 2.6x the steps/s of
/// synchronous writes); the queue bounds the memory a slow reader can make the server hold.
/// Cancellation, deadlines and shutdown are checked between steps.

#include <grpcpp/grpcpp.h>

#include <cstddef>

#include "admission.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::server {

/// Solved steps a Plan may hold queued for a slow reader before its solver waits.
inline constexpr std::size_t kPlanQueueCapacity = 256;

/// Serves one Plan call: its reactor, or a refusal (auth, draining, busy, a bad request, over the
/// in-flight budget) that finishes at once.
grpc::ServerWriteReactor<v1::PlanResponse>* plan_call(Shared& shared, grpc::CallbackServerContext* ctx,
                                                      const v1::PlanRequest* req);

}  // namespace slithers::server
