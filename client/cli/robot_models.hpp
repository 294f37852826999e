#pragma once
/// @file robot_models.hpp
/// Robot models for the subcommands: model files (Protobuf JSON of slithers.v1.RobotModel) read
/// and printed, hosted models fetched, and the message of an unknown robot.

#include <string>
#include <string_view>

#include "slithers/client/client.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/result.hpp"

namespace slithers::cli {

/// Model file -> validated core model; a JSON syntax error names its line and column.
Result<model::RobotModel> read_model_file(const std::string& file);
/// The model in the model file format (`robot show --json`, `robot import --output`).
std::string model_json(const model::RobotModel& m);
/// A hosted robot's model, for a command that needs it locally.
Result<model::RobotModel> fetch_model(const client::Client& c, const std::string& robot);
/// Prints the error of a call about `robot` (NOT_FOUND: "unknown robot" with a hint) and returns
/// its exit code.
int robot_error(std::string_view what, const Error& e, const std::string& robot, const std::string& server);

}  // namespace slithers::cli
