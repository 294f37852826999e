// The client library against a real server (slithers_server_lib in-process on 127.0.0.1:0):
// models, plans equal to the core planner in-process, errors, cancellation, retry, Track, health.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <span>
#include <sstream>
#include <thread>

#include "process.hpp"
#include "slithers/client/client.hpp"
#include "slithers/core/metrics/metrics.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/optim/planner.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/server/server.hpp"
#include "slithers_test.hpp"
#include "step_compare.hpp"

namespace slithers::testing {
namespace {

server::ServerConfig config_for(const std::string& dir, const std::string& replica) {
  server::ServerConfig c;
  c.listen = "127.0.0.1:0";
  c.model_dir = dir;
  c.log_level = "error";
  c.replica_id = replica;
  c.grace_seconds = 1.0;
  return c;
}

client::Client make_client(const std::string& target, int attempts = 4, const std::string& lb = "") {
  client::Options o;
  o.target = target;
  o.lb_policy = lb;
  o.retry.max_attempts = attempts;
  o.retry.initial_backoff = std::chrono::milliseconds(20);
  auto c = client::Client::connect(o);
  EXPECT_TRUE(c.ok()) << c.error().message;
  return std::move(c).value();
}

class ClientTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    auto s = server::Server::start(config_for(dir_->path(), "replica-a"));
    ASSERT_TRUE(s.ok()) << s.error().message;
    server_ = std::move(s).value().release();
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
    delete dir_;
    dir_ = nullptr;
  }
  std::string address() const { return "127.0.0.1:" + std::to_string(server_->port()); }

  static TempDir* dir_;
  static server::Server* server_;
};
TempDir* ClientTest::dir_ = nullptr;
server::Server* ClientTest::server_ = nullptr;

TEST_F(ClientTest, ListRobotsHasTheBuiltins) {
  auto c = make_client(address());
  auto list = c.list_robots();
  ASSERT_TRUE(list.ok()) << list.error().message;
  bool husky = false, holo = false;
  for (const auto& r : *list) {
    if (r.name == "husky_ur5e") {
      husky = true;
      EXPECT_TRUE(r.builtin);
      EXPECT_EQ(r.base_kind, model::BaseKind::kDifferentialDrive);
      EXPECT_EQ(r.num_variables, 8);
      EXPECT_EQ(r.num_joints, 6);
    }
    if (r.name == "holonomic_ur5e") {
      holo = true;
      EXPECT_EQ(r.num_variables, 9);
    }
  }
  EXPECT_TRUE(husky);
  EXPECT_TRUE(holo);
}

TEST_F(ClientTest, GetRobotEqualsTheCoreBuiltin) {
  auto c = make_client(address());
  auto entry = c.get_robot("husky_ur5e");
  ASSERT_TRUE(entry.ok()) << entry.error().message;
  EXPECT_TRUE(entry->builtin);
  EXPECT_TRUE(same_model(entry->model, model::husky_ur5e()));
}

TEST_F(ClientTest, GetUnknownRobotIsNotFound) {
  auto c = make_client(address());
  auto entry = c.get_robot("no_such_robot");
  ASSERT_FALSE(entry.ok());
  EXPECT_EQ(entry.error().code, Code::kNotFound);
  EXPECT_NE(entry.error().message.find("no_such_robot"), std::string::npos) << entry.error().message;
}

TEST_F(ClientTest, PutGetDeleteRoundTrip) {
  auto c = make_client(address());
  model::RobotModel m = model::husky_ur5e();
  m.name = "client_test_bot";
  m.description = "a copy for the client test";
  m.variables[2].position = {-1.0, 1.0};
  auto put = c.put_robot(m);
  ASSERT_TRUE(put.ok()) << put.error().message;
  EXPECT_TRUE(put->created);
  EXPECT_TRUE(same_model(put->model, m));
  auto again = c.put_robot(m);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_FALSE(again->created);
  auto got = c.get_robot("client_test_bot");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_FALSE(got->builtin);
  EXPECT_TRUE(same_model(got->model, m));
  auto list = c.list_robots();
  ASSERT_TRUE(list.ok());
  EXPECT_TRUE(std::any_of(list->begin(), list->end(), [](const auto& r) { return r.name == "client_test_bot"; }));
  ASSERT_TRUE(c.delete_robot("client_test_bot").ok());
  auto gone = c.get_robot("client_test_bot");
  ASSERT_FALSE(gone.ok());
  EXPECT_EQ(gone.error().code, Code::kNotFound);
  const Status twice = c.delete_robot("client_test_bot");
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().code, Code::kNotFound);
}

TEST_F(ClientTest, PutInvalidModelNamesTheField) {
  auto c = make_client(address());
  model::RobotModel m = model::husky_ur5e();
  m.name = "bad_bot";
  m.joints[2].screw.head<3>() *= 0.5;  // non-unit axis
  auto put = c.put_robot(m);
  ASSERT_FALSE(put.ok());
  EXPECT_EQ(put.error().code, Code::kInvalidArgument);
  EXPECT_NE(put.error().message.find("joints[2]"), std::string::npos) << put.error().message;
}

TEST_F(ClientTest, ReplacingABuiltinIsFailedPrecondition) {
  auto c = make_client(address());
  auto put = c.put_robot(model::husky_ur5e());
  ASSERT_FALSE(put.ok());
  EXPECT_EQ(put.error().code, Code::kFailedPrecondition) << put.error().message;
  const Status del = c.delete_robot("husky_ur5e");
  ASSERT_FALSE(del.ok());
  EXPECT_EQ(del.error().code, Code::kFailedPrecondition) << del.error().message;
}

TEST_F(ClientTest, PutRobotFromUrdf) {
  const std::string file = urdf_file("husky_ur5e.urdf");
  std::ifstream in(file);
  ASSERT_TRUE(in) << "missing " << file;
  std::stringstream ss;
  ss << in.rdbuf();
  model::UrdfImportOptions imp;
  imp.name = "client_urdf_husky";
  imp.base_link = "base_link";
  imp.base_kind = model::BaseKind::kDifferentialDrive;
  auto c = make_client(address());
  auto put = c.put_robot_urdf(ss.str(), imp);
  ASSERT_TRUE(put.ok()) << put.error().message;
  EXPECT_EQ(put->model.name, "client_urdf_husky");
  EXPECT_EQ(put->model.base_kind, model::BaseKind::kDifferentialDrive);
  EXPECT_EQ(put->model.num_joints(), 6);
  // Same as the core importer run locally.
  auto local = model::load_urdf(ss.str(), imp);
  ASSERT_TRUE(local.ok()) << local.error().message;
  local->description = put->model.description;  // the server may fill a default description
  EXPECT_TRUE(same_model(put->model, *local));
  auto bad = c.put_robot_urdf("<robot name='x'><link name='a'/></robot", imp);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, Code::kInvalidArgument) << bad.error().message;
  EXPECT_TRUE(c.delete_robot("client_urdf_husky").ok());
}

struct Case {
  std::string robot, path;
};

TEST_F(ClientTest, PlanEqualsCoreInProcessForThePapersSixCases) {
  auto c = make_client(address());
  for (const Case& k : {Case{"husky_ur5e", "vertical_helix"}, Case{"husky_ur5e", "sine"},
                        Case{"husky_ur5e", "horizontal_helix"}, Case{"holonomic_ur5e", "vertical_helix"},
                        Case{"holonomic_ur5e", "sine"}, Case{"holonomic_ur5e", "horizontal_helix"}}) {
    SCOPED_TRACE(k.robot + " / " + k.path);
    client::PlanRequest req;
    req.robot = k.robot;
    req.generator = client::GeneratedPath{k.path, {}};
    req.generator->params.duration = 20.0;
    req.generator->params.dt = 0.1;
    req.options.dt = 0.1;
    std::vector<optim::StepResult> streamed;
    client::PlanHooks hooks;
    hooks.on_step = [&](const optim::StepResult& s, const client::Attempt& a) {
      EXPECT_EQ(a.number, 1);
      streamed.push_back(s);
      return true;
    };
    auto r = c.plan(req, hooks);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->cancelled);
    EXPECT_EQ(r->attempt.replica, "replica-a");
    EXPECT_TRUE(r->failed_attempts.empty());

    auto local = in_process_plan(k.robot, k.path, 20.0, 0.1);
    ASSERT_EQ(local.size(), 200u);
    EXPECT_EQ(r->steps_solved, 200u);
    EXPECT_TRUE(same_steps(r->steps, local));
    EXPECT_TRUE(same_steps(streamed, local));
    // The summary's metrics are the core metrics of the same steps.
    auto m = model::builtin_model(k.robot);
    ASSERT_TRUE(m.ok());
    const auto expected = metrics::compute(*m, local, optim::zero_state(*m));
    EXPECT_DOUBLE_EQ(r->metrics.whole.position_rmse, expected.whole.position_rmse);
    EXPECT_DOUBLE_EQ(r->metrics.whole.rotation_rmse, expected.whole.rotation_rmse);
    EXPECT_DOUBLE_EQ(r->metrics.max_joint_jerk, expected.max_joint_jerk);
    EXPECT_EQ(r->metrics.bound_violations, 0u);
  }
}

TEST_F(ClientTest, PlanOfExplicitPosesEqualsCore) {
  auto c = make_client(address());
  auto p = path::generate("sine", {5.0, 0.1});
  ASSERT_TRUE(p.ok());
  client::PlanRequest req;
  req.robot = "husky_ur5e";
  req.poses = *p;
  req.max_steps_per_message = 1;
  auto r = c.plan(req);
  ASSERT_TRUE(r.ok()) << r.error().message;
  auto model = model::make_shared_model(model::husky_ur5e());
  ASSERT_TRUE(model.ok());
  // The poses travel as quaternions: plan the path the server received.
  auto local = optim::plan_all(*model, through_proto(*p), optim::PlannerOptions{}, optim::zero_state(**model));
  ASSERT_TRUE(local.ok());
  EXPECT_TRUE(same_steps(r->steps, *local));
}

TEST_F(ClientTest, PlanUnknownRobotIsNotFound) {
  auto c = make_client(address());
  client::PlanRequest req;
  req.robot = "nobody";
  req.generator = client::GeneratedPath{"sine", {2.0, 0.1}};
  auto r = c.plan(req);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kNotFound);
}

TEST_F(ClientTest, PlanWithBadOptionsNamesTheField) {
  auto c = make_client(address());
  client::PlanRequest req;
  req.robot = "husky_ur5e";
  req.generator = client::GeneratedPath{"sine", {2.0, 0.1}};
  req.options.lambda_e[3] = -1.0;
  auto r = c.plan(req);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kInvalidArgument);
  EXPECT_NE(r.error().message.find("lambda_e"), std::string::npos) << r.error().message;
  client::PlanRequest empty;
  empty.robot = "husky_ur5e";
  auto e = c.plan(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, Code::kInvalidArgument);
  EXPECT_NE(e.error().message.find("path"), std::string::npos) << e.error().message;
}

TEST_F(ClientTest, CallbackCancelsThePlan) {
  auto c = make_client(address());
  client::PlanRequest req;
  req.robot = "husky_ur5e";
  req.generator = client::GeneratedPath{"vertical_helix", {20.0, 0.01}};
  req.options.dt = 0.01;
  int seen = 0;
  client::PlanHooks hooks;
  hooks.on_step = [&](const optim::StepResult&, const client::Attempt&) { return ++seen < 10; };
  auto r = c.plan(req, hooks);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r->cancelled);
  EXPECT_EQ(seen, 10);
  EXPECT_EQ(r->steps.size(), 10u);
}

TEST_F(ClientTest, ShortDeadlineEndsWithDeadlineExceeded) {
  client::Options o;
  o.target = address();
  o.plan_timeout = std::chrono::milliseconds(1);
  auto c = client::Client::connect(o);
  ASSERT_TRUE(c.ok());
  client::PlanRequest req;
  req.robot = "husky_ur5e";
  req.generator = client::GeneratedPath{"vertical_helix", {20.0, 0.0005}};  // 40,000 steps
  req.options.dt = 0.0005;
  auto r = c->plan(req);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kDeadlineExceeded) << r.error().message;
}

TEST_F(ClientTest, HealthIsServingWithTheReplicaId) {
  auto c = make_client(address());
  auto h = c.health();
  ASSERT_TRUE(h.ok()) << h.error().message;
  EXPECT_EQ(h->status, client::ServingStatus::kServing);
  // gRPC's built-in health service may not send the replica metadata; when it does, it is ours.
  if (!h->replica.empty()) {
    EXPECT_EQ(h->replica, "replica-a");
  }
  auto planner = c.health("slithers.v1.PlannerService");
  ASSERT_TRUE(planner.ok());
  EXPECT_EQ(planner->status, client::ServingStatus::kServing);
  auto unknown = c.health("no.such.Service");
  ASSERT_TRUE(unknown.ok());
  EXPECT_EQ(unknown->status, client::ServingStatus::kServiceUnknown);
}

/// The core planner on a generated path whose goals went through the proto (as Track sends them).
std::vector<optim::StepResult> plan_of_sent_goals(const std::string& name, double duration, double dt) {
  auto p = path::generate(name, {duration, dt});
  EXPECT_TRUE(p.ok());
  auto model = model::make_shared_model(model::husky_ur5e());
  optim::PlannerOptions o;
  o.dt = dt;
  auto steps = optim::plan_all(*model, through_proto(*p), o, optim::zero_state(**model));
  EXPECT_TRUE(steps.ok());
  return std::move(steps).value();
}

TEST_F(ClientTest, TrackFedWithThePlansGoalsReproducesThePlan) {
  auto c = make_client(address());
  const auto local = plan_of_sent_goals("sine", 5.0, 0.1);
  client::TrackRequest req;
  req.robot = "husky_ur5e";
  auto session = c.track(req);
  ASSERT_TRUE(session.ok()) << session.error().message;
  const auto goals = path::generate("sine", {5.0, 0.1});
  ASSERT_TRUE(goals.ok());
  std::vector<optim::StepResult> tracked;
  for (const auto& g : *goals) {
    auto reply = session->step(g.pose, g.t);
    ASSERT_TRUE(reply.ok()) << reply.error().message;
    tracked.push_back(*reply);
  }
  EXPECT_TRUE(session->finish().ok());
  EXPECT_EQ(session->replica(), "replica-a");
  EXPECT_TRUE(same_steps(tracked, local));
}

TEST_F(ClientTest, TrackWithPreviewsReproducesTheLookaheadPlan) {
  constexpr int kLookahead = 4;
  auto c = make_client(address());
  const auto goals = path::generate("vertical_helix", {2.0, 0.1});
  ASSERT_TRUE(goals.ok());
  auto model = model::make_shared_model(model::holonomic_ur5e());
  ASSERT_TRUE(model.ok());
  optim::PlannerOptions o;
  o.dt = 0.1;
  o.lookahead = kLookahead;
  // The goals and their previews travel as quaternions: plan what the server received.
  auto local = optim::plan_all(*model, through_proto(*goals), o, optim::zero_state(**model));
  ASSERT_TRUE(local.ok()) << local.error().message;
  client::TrackRequest req;
  req.robot = "holonomic_ur5e";
  req.options = o;
  auto session = c.track(req);
  ASSERT_TRUE(session.ok()) << session.error().message;
  std::vector<optim::StepResult> tracked;
  const std::span<const path::TimedPose> all(*goals);
  for (std::size_t i = 0; i < goals->size(); ++i) {
    const auto preview = all.subspan(i + 1, std::min<std::size_t>(kLookahead - 1, goals->size() - i - 1));
    auto reply = session->step((*goals)[i].pose, (*goals)[i].t, 0.0, std::nullopt, preview);
    ASSERT_TRUE(reply.ok()) << reply.error().message;
    tracked.push_back(*reply);
  }
  EXPECT_TRUE(session->finish().ok());
  EXPECT_TRUE(same_steps(tracked, *local));
  for (std::size_t i = 0; i < tracked.size(); ++i) {
    EXPECT_EQ(tracked[i].horizon, std::min<int>(kLookahead, static_cast<int>(goals->size() - i))) << "step " << i;
    EXPECT_EQ(tracked[i].horizon, (*local)[i].horizon) << "step " << i;
  }
}

TEST_F(ClientTest, TrackWithAMeasuredStateStartsFromIt) {
  auto c = make_client(address());
  const auto local = plan_of_sent_goals("sine", 2.0, 0.1);
  client::TrackRequest req;
  req.robot = "husky_ur5e";
  auto session = c.track(req);
  ASSERT_TRUE(session.ok()) << session.error().message;
  const auto goals = path::generate("sine", {2.0, 0.1});
  ASSERT_TRUE(goals.ok());
  auto first = session->step((*goals)[0].pose, (*goals)[0].t);
  ASSERT_TRUE(first.ok()) << first.error().message;
  optim::State measured{first->world_T_base, first->u};
  measured.world_T_base.translation().x() += 0.01;  // the base is 1 cm further than planned
  auto second = session->step((*goals)[1].pose, (*goals)[1].t, 0.0, measured);
  ASSERT_TRUE(second.ok()) << second.error().message;
  // Independent truth: the core step planner from the same measured state.
  auto model = model::make_shared_model(model::husky_ur5e());
  ASSERT_TRUE(model.ok());
  auto planner = optim::StepPlanner::create(*model, optim::PlannerOptions{}, optim::zero_state(**model));
  ASSERT_TRUE(planner.ok());
  (void)planner->step(local[0].world_T_goal, local[0].t);
  const optim::State sent{through_proto(measured.world_T_base), measured.u};  // as the server got it
  ASSERT_TRUE(planner->set_measured_state(sent).ok());
  const auto expected = planner->step(local[1].world_T_goal, local[1].t, local[1].t - local[0].t);
  EXPECT_TRUE(matrix_near(second->u, expected.u, 0.0));
  EXPECT_TRUE(se3_near(second->world_T_base, expected.world_T_base, 1e-12));
  EXPECT_FALSE(se3_near(second->world_T_base, local[1].world_T_base, 1e-4));
}

TEST(ClientOptionsTest, BadOptionsNameTheField) {
  client::Options o;
  o.lb_policy = "least_busy";
  auto c = client::Client::connect(o);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, Code::kInvalidArgument);
  EXPECT_NE(c.error().message.find("lb_policy"), std::string::npos) << c.error().message;
  o = client::Options{};
  o.target = "";
  ASSERT_FALSE(client::Client::connect(o).ok());
  o = client::Options{};
  o.retry.max_attempts = 0;
  auto a = client::Client::connect(o);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("max_attempts"), std::string::npos);
  o = client::Options{};
  o.max_message_bytes = 0;
  ASSERT_FALSE(client::Client::connect(o).ok());
}

TEST(ClientOptionsTest, CheckOptionsChecksValuesAndReadsNoFile) {
  client::Options o;
  o.tls_ca_file = "/nonexistent/ca.pem";  // a file problem is connect()'s, not a value problem
  o.token = "has a space";
  EXPECT_TRUE(client::check_options(o).ok());
  EXPECT_FALSE(client::Client::connect(o).ok());
  o.tls_cert_file = "/nonexistent/cert.pem";  // without its key
  const Status pair = client::check_options(o);
  ASSERT_FALSE(pair.ok());
  EXPECT_EQ(pair.error().code, Code::kInvalidArgument);
  EXPECT_NE(pair.error().message.find("tls_key_file"), std::string::npos) << pair.error().message;
  o = client::Options{};
  o.tls_server_name = "localhost";  // without TLS
  EXPECT_FALSE(client::check_options(o).ok());
  o = client::Options{};
  o.target = "";
  EXPECT_FALSE(client::check_options(o).ok());
}

TEST(ClientUnreachableTest, NoServerIsUnavailableAfterTheRetries) {
  // A port nobody listens on: bind one, read its number, close it.
  auto s = server::Server::start(config_for("", "gone"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::string target = "127.0.0.1:" + std::to_string((*s)->port());
  (*s)->shutdown(std::chrono::milliseconds(0));
  s->reset();
  auto c = make_client(target, 3);
  auto list = c.list_robots();
  ASSERT_FALSE(list.ok());
  EXPECT_EQ(list.error().code, Code::kUnavailable);
  EXPECT_NE(list.error().message.find("after 3 attempts"), std::string::npos) << list.error().message;
  client::PlanRequest req;
  req.robot = "husky_ur5e";
  req.generator = client::GeneratedPath{"sine", {2.0, 0.1}};
  int retries = 0;
  client::PlanHooks hooks;
  hooks.on_retry = [&](const client::Attempt& next, const Error& e) {
    ++retries;
    EXPECT_EQ(next.number, retries + 1);
    EXPECT_EQ(e.code, Code::kUnavailable);
  };
  auto r = c.plan(req, hooks);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, Code::kUnavailable);
  EXPECT_EQ(retries, 2);
  auto h = c.health();
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.error().code, Code::kUnavailable);
}

// A replica that goes away mid-stream: the plan restarts on the other replica and the result is
// the complete plan of that one attempt, equal to the core planner's.
TEST(ClientRetryTest, BrokenStreamRestartsOnAnotherReplicaWithoutMixing) {
  TempDir dir_a, dir_b;
  auto a = server::Server::start(config_for(dir_a.path(), "replica-a"));
  auto b = server::Server::start(config_for(dir_b.path(), "replica-b"));
  ASSERT_TRUE(a.ok() && b.ok());
  std::map<std::string, server::Server*> by_id{{"replica-a", a->get()}, {"replica-b", b->get()}};
  const std::string target = "ipv4:127.0.0.1:" + std::to_string((*a)->port()) + ",127.0.0.1:" +
                             std::to_string((*b)->port());
  auto c = make_client(target, 4, "round_robin");

  client::PlanRequest req;
  req.robot = "husky_ur5e";
  // 5,000 steps: far more than the server can queue for a reader that has stopped reading.
  req.generator = client::GeneratedPath{"vertical_helix", {10.0, 0.002}};
  req.options.dt = 0.002;
  std::thread killer;
  std::string killed;
  std::vector<int> attempts_seen;
  int retries = 0;
  std::size_t steps_in_attempt = 0;
  client::PlanHooks hooks;
  hooks.on_step = [&](const optim::StepResult& s, const client::Attempt& att) {
    if (attempts_seen.empty() || attempts_seen.back() != att.number) {
      attempts_seen.push_back(att.number);
      steps_in_attempt = 0;
    }
    EXPECT_EQ(static_cast<std::size_t>(s.step), steps_in_attempt);  // each attempt restarts at 0
    ++steps_in_attempt;
    if (att.number == 1 && s.step == 50) {
      killed = att.replica;
      server::Server* victim = by_id.at(att.replica);
      killer = std::thread([victim] { victim->shutdown(std::chrono::milliseconds(0)); });
      while (!victim->shutting_down()) std::this_thread::yield();
    }
    return true;
  };
  hooks.on_retry = [&](const client::Attempt&, const Error& e) {
    ++retries;
    EXPECT_EQ(e.code, Code::kUnavailable) << e.message;
  };
  auto r = c.plan(req, hooks);
  if (killer.joinable()) killer.join();
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_FALSE(killed.empty());
  EXPECT_GE(retries, 1);
  EXPECT_GE(r->attempt.number, 2);
  EXPECT_NE(r->attempt.replica, killed);
  EXPECT_EQ(r->failed_attempts.size(), static_cast<std::size_t>(r->attempt.number - 1));
  const auto local = in_process_plan("husky_ur5e", "vertical_helix", 10.0, 0.002);
  ASSERT_EQ(local.size(), 5000u);
  EXPECT_TRUE(same_steps(r->steps, local));
}

}  // namespace
}  // namespace slithers::testing
