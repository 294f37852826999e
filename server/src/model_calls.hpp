#pragma once
/// @file model_calls.hpp
/// The unary calls on the hosted models (private to server/src): ListRobots, GetRobot, PutRobot
/// and DeleteRobot. Each runs inside one frame (model_calls.cpp: the replica id, admit(), one log
/// line, the finish) around its own body.

#include <grpcpp/grpcpp.h>

#include "admission.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::server {

grpc::ServerUnaryReactor* list_robots(Shared& shared, grpc::CallbackServerContext* ctx,
                                      v1::ListRobotsResponse* resp);
grpc::ServerUnaryReactor* get_robot(Shared& shared, grpc::CallbackServerContext* ctx, const v1::GetRobotRequest& req,
                                    v1::GetRobotResponse* resp);
/// Writes go to the repository (ModelRepository::put): persisted before the answer.
grpc::ServerUnaryReactor* put_robot(Shared& shared, grpc::CallbackServerContext* ctx, const v1::PutRobotRequest& req,
                                    v1::PutRobotResponse* resp);
grpc::ServerUnaryReactor* delete_robot(Shared& shared, grpc::CallbackServerContext* ctx,
                                       const v1::DeleteRobotRequest& req);

}  // namespace slithers::server
