#include "model_calls.hpp"

#include <spdlog/spdlog.h>

#include <string>
#include <string_view>

#include "slithers/convert/convert.hpp"
#include "slithers/convert/status.hpp"
#include "slithers/server/logging.hpp"
#include "slithers/server/requests.hpp"

namespace slithers::server {
namespace {

/// The frame of every model call: the replica id (begin_call), the token check and draining
/// (admit), then `body`, one log line "<method> peer= robot= duration_ms= status=" whatever the
/// outcome, and the finish. `body(&robot)` does the call's work and returns its status; it names
/// the model for the log in `robot` (a call refused by admit() logs "-": its request is not looked
/// at).
template <typename Body>
grpc::ServerUnaryReactor* model_call(Shared& shared, grpc::CallbackServerContext* ctx, std::string_view method,
                                     Body&& body) {
  const auto t0 = begin_call(shared, ctx);
  std::string robot = "-";
  Status status = admit(shared, *ctx, method);
  if (status) status = body(&robot);
  spdlog::info("{} peer={} robot={} duration_ms={:.2f} status={}", method, ctx->peer(),
               robot.empty() ? "-" : log_safe(robot), ms_since(t0), status_text(status));
  auto* reactor = ctx->DefaultReactor();
  reactor->Finish(convert::to_grpc_status(status));
  return reactor;
}

}  // namespace

grpc::ServerUnaryReactor* list_robots(Shared& shared, grpc::CallbackServerContext* ctx,
                                      v1::ListRobotsResponse* resp) {
  return model_call(shared, ctx, "ListRobots", [&](std::string*) {
    for (const auto& e : shared.repo->list()) *resp->add_robots() = convert::robot_info(*e.model, e.builtin);
    return Status::Ok();
  });
}

grpc::ServerUnaryReactor* get_robot(Shared& shared, grpc::CallbackServerContext* ctx, const v1::GetRobotRequest& req,
                                    v1::GetRobotResponse* resp) {
  return model_call(shared, ctx, "GetRobot", [&](std::string* robot) -> Status {
    *robot = req.name();
    if (auto s = convert::validate_model_name(req.name(), "name"); !s) return s;
    auto e = shared.repo->get(req.name());
    if (!e) return not_found_robot(req.name(), "name");
    *resp->mutable_model() = convert::to_proto(*e->model);
    resp->set_builtin(e->builtin);
    return Status::Ok();
  });
}

grpc::ServerUnaryReactor* put_robot(Shared& shared, grpc::CallbackServerContext* ctx, const v1::PutRobotRequest& req,
                                    v1::PutRobotResponse* resp) {
  return model_call(shared, ctx, "PutRobot", [&](std::string* robot) -> Status {
    auto shared_model = model_from_put_request(req, robot);
    if (!shared_model) return shared_model.error();
    auto created = shared.repo->put(*shared_model);
    if (!created) {
      const Error& e = created.error();
      if (e.code != Code::kFailedPrecondition || e.message.find("built-in") == std::string::npos) {
        spdlog::error("PutRobot '{}': could not persist the model: {}", log_safe(*robot), log_safe(e.message, 512));
      }
      return e;
    }
    *resp->mutable_model() = convert::to_proto(**shared_model);
    resp->set_created(*created);
    return Status::Ok();
  });
}

grpc::ServerUnaryReactor* delete_robot(Shared& shared, grpc::CallbackServerContext* ctx,
                                       const v1::DeleteRobotRequest& req) {
  return model_call(shared, ctx, "DeleteRobot", [&](std::string* robot) -> Status {
    *robot = req.name();
    if (auto s = convert::validate_model_name(req.name(), "name"); !s) return s;
    auto s = shared.repo->remove(req.name());
    if (!s && s.error().code != Code::kNotFound && s.error().code != Code::kFailedPrecondition) {
      spdlog::error("DeleteRobot '{}': {}", log_safe(req.name()), log_safe(s.error().message, 512));
    }
    return s;
  });
}

}  // namespace slithers::server
