#include "robot_models.hpp"

#include <fmt/format.h>

#include <iostream>
#include <utility>

#include "cli_common.hpp"
#include "json_syntax.hpp"
#include "slithers/convert/convert.hpp"

namespace slithers::cli {

Result<model::RobotModel> read_model_file(const std::string& file) {
  auto text = read_text_file(file);
  if (!text) return std::move(text).error();
  auto msg = convert::model_from_json(*text, file);
  if (!msg) {
    // Protobuf's parser says what but not where: point at the line of a syntax error.
    if (const auto syntax = json_syntax_error(*text))
      return invalid_argument(fmt::format("{}:{}:{}: invalid JSON: {}", file, syntax->line, syntax->column,
                                          syntax->message));
    return std::move(msg).error();
  }
  auto m = convert::model_from_proto(*msg, file);
  if (!m) return std::move(m).error();
  return **m;
}

std::string model_json(const model::RobotModel& m) { return convert::model_to_json(convert::to_proto(m)); }

Result<model::RobotModel> fetch_model(const client::Client& c, const std::string& robot) {
  auto entry = c.get_robot(robot);
  if (!entry) return std::move(entry).error();
  return std::move(entry)->model;
}

int robot_error(std::string_view what, const Error& e, const std::string& robot, const std::string& server) {
  if (e.code == Code::kNotFound) {
    std::cerr << "slithers: error: " << what << ": unknown robot '" << robot << "' on " << server
              << " (NOT_FOUND: " << e.message << ")\n  hint: `slithers robots` lists the hosted robots\n";
    return kExitNotFound;
  }
  return report_error(what, e, server);
}

}  // namespace slithers::cli
