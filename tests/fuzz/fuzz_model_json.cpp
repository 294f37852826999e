/// @file fuzz_model_json.cpp
/// Fuzz target: what the server does with a <name>.json of its model directory at start-up
/// (server/src/model_repository.cpp load()): convert::model_from_json, convert::model_from_proto,
/// model::make_shared_model. A model accepted there must survive being stored again: to_proto +
/// model_to_json + the same three steps accept it and give the same message back (else a hosted
/// model would be lost at the next restart).

#include <string>

#include "fuzz_target.hpp"
#include "model_compare.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/model/robot_model.hpp"

namespace {

using namespace slithers;

/// The repository's load path; nullptr and the message in `why` where it rejects the text.
std::shared_ptr<const model::RobotModel> load(std::string_view json, std::string_view source, std::string* why) {
  const auto rejected = [&](const Error& e) {
    SLITHERS_FUZZ_CHECK(!e.message.empty(), "an error without a message");
    *why = e.message;
    return nullptr;
  };
  auto proto = convert::model_from_json(json, source);
  if (!proto) return rejected(proto.error());
  auto m = convert::model_from_proto(*proto, "model");  // validated and shared
  if (!m) return rejected(m.error());
  return std::move(m).value();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string why;
  const auto model = load(fuzz::as_text(data, size), "fuzz.json", &why);
  if (!model) return 0;

  const v1::RobotModel stored = convert::to_proto(*model);
  const std::string json = convert::model_to_json(stored);
  SLITHERS_FUZZ_CHECK(!json.empty(), "model_to_json printed nothing");
  const auto reloaded = load(json, "stored.json", &why);
  SLITHERS_FUZZ_CHECK(reloaded != nullptr, "a model accepted once is rejected after storing it: " + why + "\n" + json);
  const std::string diff = fuzz::model_difference(*model, *reloaded);
  SLITHERS_FUZZ_CHECK(diff.empty(), "storing and reloading changed the model's " + diff + ":\n" + json);
  return 0;
}
