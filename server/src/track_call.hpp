#pragma once
/// @file track_call.hpp
/// The Track call (private to server/src): a closed-loop session. The first message is a
/// TrackStart (prepare_track), then every TrackGoal (prepare_track_goal) is solved at once and
/// answered with its step. The session ends when the client closes its side, at its deadline or
/// the --max-track-seconds ceiling, after --track-start-timeout-seconds without a start or
/// --track-idle-timeout-seconds without a goal (the watchdog's on_tick), or at shutdown.

#include <grpcpp/grpcpp.h>

#include "admission.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::server {

/// Serves one Track call: its reactor, or a refusal (auth, draining, busy) that finishes at once.
grpc::ServerBidiReactor<v1::TrackRequest, v1::TrackResponse>* track_call(Shared& shared,
                                                                         grpc::CallbackServerContext* ctx);

}  // namespace slithers::server
