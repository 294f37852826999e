// The model repository through the service: PutRobot persists atomically and survives a
// restart; corrupt files are skipped; DeleteRobot removes the file.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "service_test_support.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers_test.hpp"

namespace slithers::testing {
namespace {

using grpc::StatusCode;

model::RobotModel custom_model(const std::string& name) {
  auto m = model::builtin_model("holonomic_ur5e");
  EXPECT_TRUE(m.ok());
  model::RobotModel c = *m;
  c.name = name;
  c.description = "a holonomic UR5e with a slower base";
  c.variables[1].velocity = {-0.5, 0.5};
  c.variables[4].max_acceleration = 3.0;
  return c;
}

grpc::Status put(v1::PlannerService::Stub& stub, const model::RobotModel& m, v1::PutRobotResponse* resp) {
  grpc::ClientContext ctx;
  v1::PutRobotRequest req;
  *req.mutable_model() = convert::to_proto(m);
  return stub.PutRobot(&ctx, req, resp);
}

std::vector<std::string> hosted(v1::PlannerService::Stub& stub) {
  grpc::ClientContext ctx;
  v1::ListRobotsResponse resp;
  EXPECT_TRUE(stub.ListRobots(&ctx, v1::ListRobotsRequest{}, &resp).ok());
  std::vector<std::string> names;
  for (const auto& r : resp.robots()) names.push_back(r.name());
  return names;
}

TEST(ServiceRepository, PutRobotThenRestartStillHostsTheModel) {
  TempDir dir;
  const auto model = custom_model("slow_holonomic");
  {
    auto live = start_server(test_config(dir.str()));
    ASSERT_NE(live, nullptr);
    v1::PutRobotResponse resp;
    ASSERT_TRUE(put(*live->stub, model, &resp).ok());
    EXPECT_TRUE(resp.created());
    ASSERT_TRUE(put(*live->stub, model, &resp).ok());
    EXPECT_FALSE(resp.created());  // replaced
    live->server->shutdown(std::chrono::milliseconds(0));
  }
  const auto file = dir.path() / "slow_holonomic.json";
  ASSERT_TRUE(std::filesystem::exists(file));
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "leftover " << e.path();
  }

  auto live = start_server(test_config(dir.str()));
  ASSERT_NE(live, nullptr);
  const auto names = hosted(*live->stub);
  EXPECT_NE(std::find(names.begin(), names.end(), "slow_holonomic"), names.end());
  grpc::ClientContext ctx;
  v1::GetRobotRequest req;
  req.set_name("slow_holonomic");
  v1::GetRobotResponse resp;
  ASSERT_TRUE(live->stub->GetRobot(&ctx, req, &resp).ok());
  EXPECT_FALSE(resp.builtin());
  auto back = convert::model_from_proto(resp.model());
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ((*back)->description, model.description);
  EXPECT_EQ((*back)->variables[1].velocity.upper, 0.5);
  EXPECT_EQ((*back)->variables[4].max_acceleration, 3.0);
  ASSERT_EQ((*back)->joints.size(), model.joints.size());
  for (std::size_t i = 0; i < model.joints.size(); ++i) EXPECT_EQ((*back)->joints[i].screw, model.joints[i].screw);

  // The hosted model plans like the same model sent inline.
  v1::PlanRequest by_name = generated_request("slow_holonomic", "sine", 1.0);
  v1::PlanRequest inline_req = by_name;
  *inline_req.mutable_model() = convert::to_proto(model);
  const auto a = run_plan(*live->stub, by_name);
  const auto b = run_plan(*live->stub, inline_req);
  ASSERT_TRUE(a.status.ok()) << a.status.error_message();
  ASSERT_TRUE(b.status.ok()) << b.status.error_message();
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    ASSERT_EQ(a.steps[i].u_size(), b.steps[i].u_size());
    for (int k = 0; k < a.steps[i].u_size(); ++k) EXPECT_EQ(a.steps[i].u(k), b.steps[i].u(k)) << i << "," << k;
  }

  // Delete removes it from the server and the directory, across a restart too.
  {
    grpc::ClientContext dctx;
    v1::DeleteRobotRequest dreq;
    dreq.set_name("slow_holonomic");
    v1::DeleteRobotResponse dresp;
    ASSERT_TRUE(live->stub->DeleteRobot(&dctx, dreq, &dresp).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(file));
  live.reset();
  live = start_server(test_config(dir.str()));
  ASSERT_NE(live, nullptr);
  const auto after = hosted(*live->stub);
  EXPECT_EQ(std::find(after.begin(), after.end(), "slow_holonomic"), after.end());
}

TEST(ServiceRepository, CorruptFilesAreSkipped) {
  TempDir dir;
  {
    std::ofstream(dir.path() / "garbage.json") << "{ this is not json";
    std::ofstream(dir.path() / "unknown_field.json") << R"({"name": "unknown_field", "colour": "red"})";
    auto wrong = custom_model("other_name");
    std::ofstream(dir.path() / "wrong_name.json") << convert::model_to_json(convert::to_proto(wrong));
    auto bad = convert::to_proto(custom_model("bad_screw"));
    bad.mutable_joints(2)->mutable_screw()->mutable_omega()->set_y(3.0);
    std::ofstream(dir.path() / "bad_screw.json") << convert::model_to_json(bad);
    std::ofstream(dir.path() / "husky_ur5e.json") << convert::model_to_json(convert::to_proto(custom_model("husky_ur5e")));
    std::ofstream(dir.path() / "good.json") << convert::model_to_json(convert::to_proto(custom_model("good")));
    std::ofstream(dir.path() / ".good.json.tmp.abc123") << "{ half";  // an interrupted write
    std::ofstream(dir.path() / "README.txt") << "not a model";
  }
  auto live = start_server(test_config(dir.str()));
  ASSERT_NE(live, nullptr);
  EXPECT_EQ(hosted(*live->stub), (std::vector<std::string>{"good", "holonomic_ur5e", "holonomic_ur5e_limits",
                                                            "husky_ur5e", "husky_ur5e_limits"}));
  EXPECT_EQ(live->server->models().skipped_files().size(), 5u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / ".good.json.tmp.abc123"));
  auto husky = live->server->models().get("husky_ur5e");
  ASSERT_TRUE(husky.has_value());
  EXPECT_TRUE(husky->builtin);  // the file did not replace the built-in
}

TEST(ServiceRepository, ReadOnlyDirectoryGivesAClearErrorAndKeepsServing) {
  TempDir dir;
  const auto models = dir.path() / "models";
  auto live = start_server(test_config(models.string()));
  ASSERT_NE(live, nullptr);
  if (::geteuid() == 0) {
    // Root ignores permissions: make the directory unusable by putting a file in its place.
    std::filesystem::remove_all(models);
    std::ofstream(models) << "not a directory";
  } else {
    std::filesystem::permissions(models, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec);
  }
  v1::PutRobotResponse resp;
  const auto s = put(*live->stub, custom_model("nope"), &resp);
  EXPECT_EQ(s.error_code(), StatusCode::FAILED_PRECONDITION) << s.error_message();
  EXPECT_NE(s.error_message().find("model repository"), std::string::npos) << s.error_message();
  const auto names = hosted(*live->stub);
  EXPECT_EQ(std::find(names.begin(), names.end(), "nope"), names.end());
  EXPECT_TRUE(run_plan(*live->stub, generated_request("husky_ur5e", "sine", 0.5)).status.ok());
}

TEST(ServiceRepository, PutRobotFromUrdfStoresTheImportedModel) {
  std::ifstream in(urdf_file("ur5e.urdf"));
  ASSERT_TRUE(in) << "cannot read " << urdf_file("ur5e.urdf");
  std::stringstream text;
  text << in.rdbuf();
  TempDir dir;
  auto live = start_server(test_config(dir.str()));
  ASSERT_NE(live, nullptr);
  grpc::ClientContext ctx;
  v1::PutRobotRequest req;
  req.mutable_urdf()->set_text(text.str());
  req.mutable_urdf()->set_name("ur5e_from_urdf");
  v1::PutRobotResponse resp;
  const auto s = live->stub->PutRobot(&ctx, req, &resp);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(resp.model().name(), "ur5e_from_urdf");
  EXPECT_EQ(resp.model().joints_size(), 6);
  EXPECT_EQ(resp.model().base_kind(), v1::BASE_KIND_FIXED);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "ur5e_from_urdf.json"));
}

}  // namespace
}  // namespace slithers::testing
