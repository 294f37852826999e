// The `slithers` CLI as a user runs it (a subprocess) against a real server in-process: output,
// files, and the exit code and message of every failure.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>
#include <fstream>
#include <limits>
#include <sstream>

#include "process.hpp"
#include "slithers/convert/convert.hpp"
#include "slithers/core/io/path_csv.hpp"
#include "slithers/core/io/trajectory_csv.hpp"
#include "slithers/core/model/robot_model.hpp"
#include "slithers/core/path/path.hpp"
#include "slithers/server/server.hpp"
#include "slithers_test.hpp"
#include "step_compare.hpp"

namespace slithers::testing {
namespace {

// The CLI's documented exit codes (client/cli/cli_common.hpp), restated as the contract.
constexpr int kOk = 0, kFailure = 1, kUsage = 2, kUnreachable = 3, kNotFound = 4, kRejected = 5, kBadFile = 6;

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

void write_file(const std::string& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
}

std::string read_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    models_ = new TempDir();
    server::ServerConfig c;
    c.listen = "127.0.0.1:0";
    c.model_dir = models_->path();
    c.log_level = "error";
    c.replica_id = "cli-replica";
    c.grace_seconds = 1.0;
    auto s = server::Server::start(c);
    ASSERT_TRUE(s.ok()) << s.error().message;
    server_ = std::move(s).value().release();
  }
  static void TearDownTestSuite() {
    delete server_;
    delete models_;
  }
  static std::string server() { return "127.0.0.1:" + std::to_string(server_->port()); }
  /// Runs the CLI with --server pointing at the test server.
  static ProcessResult cli(std::vector<std::string> args) {
    args.insert(args.begin(), {"--server", server()});
    return run_cli(args);
  }

  TempDir tmp_;
  static TempDir* models_;
  static server::Server* server_;
};
TempDir* CliTest::models_ = nullptr;
server::Server* CliTest::server_ = nullptr;

TEST(CliHelpTest, EverySubcommandHasHelp) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"robots", "--help"}, {"robot", "--help"}, {"robot", "show", "--help"},
        {"robot", "put", "--help"}, {"robot", "delete", "--help"}, {"robot", "import", "--help"},
        {"plan", "--help"}, {"plan-batch", "--help"}, {"report", "--help"}, {"health", "--help"}}) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.exit_code, kOk) << args[0] << ": " << r.err;
    EXPECT_TRUE(contains(r.out, "Usage")) << r.out;
  }
  const auto plan = run_cli({"plan", "--help"});
  for (const char* flag : {"--robot", "--path", "--path-file", "--duration", "--dt", "--lambda-e", "--error-model",
                           "--algorithm", "--tolerance", "--lookahead", "--csv", "--report", "--server"})
    EXPECT_TRUE(contains(plan.out, flag)) << flag;
  EXPECT_TRUE(contains(run_cli({"plan-batch", "--help"}).out, "--lookahead"));
  EXPECT_TRUE(contains(run_cli({"--help"}).out, "Exit codes"));
}

TEST(CliUsageTest, BadCommandLinesExitTwo) {
  EXPECT_EQ(run_cli({}).exit_code, kUsage);
  EXPECT_EQ(run_cli({"frobnicate"}).exit_code, kUsage);
  EXPECT_EQ(run_cli({"plan", "--path", "sine"}).exit_code, kUsage);  // no --robot
  const auto both = run_cli({"plan", "--robot", "x", "--path", "sine", "--path-file", "p.csv"});
  EXPECT_EQ(both.exit_code, kUsage);
  const auto none = run_cli({"plan", "--robot", "x"});
  EXPECT_EQ(none.exit_code, kUsage);
  EXPECT_TRUE(contains(none.err, "--path")) << none.err;
  EXPECT_EQ(run_cli({"plan", "--robot", "x", "--path", "spiral"}).exit_code, kUsage);
  EXPECT_EQ(run_cli({"--lb-policy", "fastest", "health"}).exit_code, kUsage);
  // --lookahead is checked before connecting (127.0.0.1:1 is no server).
  for (const char* bad : {"0", "101", "-3", "five", "2.5"}) {
    for (const char* cmd : {"plan", "plan-batch"}) {
      std::vector<std::string> args{"--server", "127.0.0.1:1", cmd, "--robot", "husky_ur5e", "--lookahead", bad};
      if (std::string(cmd) == "plan") {
        args.insert(args.end(), {"--path", "sine"});
      } else {
        args.insert(args.end(), {"--path-dir", ".", "--out-dir", "."});
      }
      const auto r = run_cli(args);
      EXPECT_EQ(r.exit_code, kUsage) << cmd << " --lookahead " << bad << ": " << r.err;
      EXPECT_TRUE(contains(r.err, "--lookahead")) << cmd << " --lookahead " << bad << ": " << r.err;
    }
  }
}

TEST(CliUnreachableTest, NoServerExitsThreeWithAClearMessage) {
  // Port 1 on loopback: nothing listens there (and it needs root to bind).
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"robots"}, {"robot", "show", "husky_ur5e"}, {"health"},
        {"plan", "--robot", "husky_ur5e", "--path", "sine"}}) {
    std::vector<std::string> full{"--server", "127.0.0.1:1", "--retries", "0"};
    full.insert(full.end(), args.begin(), args.end());
    const auto r = run_cli(full);
    EXPECT_EQ(r.exit_code, kUnreachable) << args[0] << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "cannot reach the server at 127.0.0.1:1")) << r.err;
  }
}

TEST_F(CliTest, RobotsListsTheBuiltins) {
  const auto r = cli({"robots"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "husky_ur5e"));
  EXPECT_TRUE(contains(r.out, "holonomic_ur5e"));
  EXPECT_TRUE(contains(r.out, "differential_drive"));
}

TEST_F(CliTest, RobotShowPrintsTheModel) {
  const auto r = cli({"robot", "show", "husky_ur5e"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "shoulder_pan"));
  EXPECT_TRUE(contains(r.out, "differential_drive"));
  const auto json = cli({"robot", "show", "husky_ur5e", "--json"});
  ASSERT_EQ(json.exit_code, kOk) << json.err;
  auto msg = convert::model_from_json(json.out, "stdout");
  ASSERT_TRUE(msg.ok()) << msg.error().message;
  auto m = convert::model_from_proto(*msg);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_TRUE(same_model(**m, model::husky_ur5e()));
}

TEST_F(CliTest, UnknownRobotExitsFour) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"robot", "show", "nobody"}, {"robot", "delete", "nobody"},
        {"plan", "--robot", "nobody", "--path", "sine"}}) {
    const auto r = cli(args);
    EXPECT_EQ(r.exit_code, kNotFound) << r.err;
    EXPECT_TRUE(contains(r.err, "unknown robot 'nobody'")) << r.err;
  }
}

TEST_F(CliTest, RobotPutShowDelete) {
  model::RobotModel m = model::holonomic_ur5e();
  m.name = "cli_put_bot";
  const std::string file = tmp_.file("bot.json");
  write_file(file, convert::model_to_json(convert::to_proto(m)));
  const auto put = cli({"robot", "put", file});
  ASSERT_EQ(put.exit_code, kOk) << put.err;
  EXPECT_TRUE(contains(put.out, "created robot 'cli_put_bot'")) << put.out;
  const auto again = cli({"robot", "put", file});
  ASSERT_EQ(again.exit_code, kOk) << again.err;
  EXPECT_TRUE(contains(again.out, "replaced")) << again.out;
  EXPECT_EQ(cli({"robot", "show", "cli_put_bot"}).exit_code, kOk);
  EXPECT_TRUE(contains(cli({"robots"}).out, "cli_put_bot"));
  EXPECT_EQ(cli({"robot", "delete", "cli_put_bot"}).exit_code, kOk);
  EXPECT_EQ(cli({"robot", "show", "cli_put_bot"}).exit_code, kNotFound);
}

TEST_F(CliTest, InvalidModelFilesExitSix) {
  const auto missing = cli({"robot", "put", tmp_.file("nope.json")});
  EXPECT_EQ(missing.exit_code, kBadFile);
  EXPECT_TRUE(contains(missing.err, "nope.json")) << missing.err;
  const std::string broken = tmp_.file("broken.json");
  write_file(broken, "{\n  \"name\": \"x\",\n  \"base_kind\": \n}\n");
  const auto bad = cli({"robot", "put", broken});
  EXPECT_EQ(bad.exit_code, kBadFile);
  EXPECT_TRUE(contains(bad.err, "broken.json:4:1")) << bad.err;  // the line of the syntax error
  // Valid JSON, invalid model: the field is named.
  model::RobotModel m = model::husky_ur5e();
  m.name = "bad_axis";
  m.joints[1].screw.head<3>() *= 2.0;
  const std::string invalid = tmp_.file("invalid.json");
  write_file(invalid, convert::model_to_json(convert::to_proto(m)));
  const auto inv = cli({"robot", "put", invalid});
  EXPECT_EQ(inv.exit_code, kBadFile);
  EXPECT_TRUE(contains(inv.err, "joints[1]")) << inv.err;
}

TEST_F(CliTest, ServerSideValidationExitsFive) {
  // A path shorter than one step: only the server's generator knows.
  const auto r = cli({"plan", "--robot", "husky_ur5e", "--path", "sine", "--duration", "0.05"});
  EXPECT_EQ(r.exit_code, kRejected) << r.err;
  EXPECT_TRUE(contains(r.err, "path.generator")) << r.err;
  EXPECT_TRUE(contains(r.err, "INVALID_ARGUMENT")) << r.err;
  const auto builtin = cli({"robot", "delete", "husky_ur5e"});
  EXPECT_EQ(builtin.exit_code, kRejected) << builtin.err;
}

TEST_F(CliTest, InvalidPathFileExitsSixNamingTheLine) {
  const std::string file = tmp_.file("poses.csv");
  write_file(file,
             "t,x,y,z,qw,qx,qy,qz\n"
             "0,1,0,0.5,1,0,0,0\n"
             "0.1,1,0,0.5,0.5,0,0,0\n");
  const auto r = cli({"plan", "--robot", "husky_ur5e", "--path-file", file});
  EXPECT_EQ(r.exit_code, kBadFile) << r.err;
  EXPECT_TRUE(contains(r.err, "poses.csv:3")) << r.err;
  const auto missing = cli({"plan", "--robot", "husky_ur5e", "--path-file", tmp_.file("none.csv")});
  EXPECT_EQ(missing.exit_code, kBadFile) << missing.err;
  EXPECT_TRUE(contains(missing.err, "none.csv")) << missing.err;
}

TEST_F(CliTest, PlanWritesTheTrajectoryCsvAndPrintsTheMetrics) {
  const std::string csv = tmp_.file("traj.csv");
  const auto r = cli({"plan", "--robot", "husky_ur5e", "--path", "sine", "--duration", "3", "--csv", csv});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  // Not a terminal: plain progress lines, then the metrics.
  EXPECT_TRUE(contains(r.out, "step 1/30")) << r.out;
  EXPECT_TRUE(contains(r.out, "step 30/30")) << r.out;
  EXPECT_TRUE(contains(r.out, "replica cli-replica")) << r.out;
  EXPECT_TRUE(contains(r.out, "position RMSE")) << r.out;
  EXPECT_TRUE(contains(r.out, "max joint vel / acc / jerk")) << r.out;
  EXPECT_TRUE(contains(r.out, "trajectory CSV: " + csv)) << r.out;

  const auto m = model::husky_ur5e();
  const std::string text = read_file(csv);
  const std::string header = text.substr(0, text.find('\n'));
  std::string expected_header;
  for (const auto& col : io::trajectory_columns(m)) expected_header += (expected_header.empty() ? "" : ",") + col;
  expected_header += ",active_bounds,start_outside,singular_value_ratio";
  EXPECT_EQ(header, expected_header);
  EXPECT_EQ(header.rfind("step,t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,base_omega,base_v,"
                         "shoulder_pan,shoulder_lift,elbow,wrist_1,wrist_2,wrist_3,ee_x",
                         0),
            0u)
      << header;
  std::istringstream in(text);
  auto steps = io::read_trajectory(in, m, csv);
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  // 17 significant digits: the CSV holds the plan of the core planner exactly.
  const auto local = in_process_plan("husky_ur5e", "sine", 3.0, 0.1);
  ASSERT_EQ(steps->size(), local.size());
  for (std::size_t i = 0; i < local.size(); ++i) {
    EXPECT_EQ((*steps)[i].u, local[i].u) << "step " << i;
    EXPECT_EQ((*steps)[i].position_error, local[i].position_error) << "step " << i;
  }
}

TEST_F(CliTest, PlanOfAPathFile) {
  auto p = path::generate("horizontal_helix", {2.0, 0.1});
  ASSERT_TRUE(p.ok());
  std::ostringstream ss;
  io::write_path(ss, *p);
  const std::string file = tmp_.file("helix.csv");
  write_file(file, ss.str());
  const std::string csv = tmp_.file("out.csv");
  const auto r = cli({"plan", "--robot", "holonomic_ur5e", "--path-file", file, "--csv", csv, "-q"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_FALSE(contains(r.out, "step 1/")) << "quiet prints no progress";
  std::istringstream in(read_file(csv));
  auto steps = io::read_trajectory(in, model::holonomic_ur5e(), csv);
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  EXPECT_EQ(steps->size(), 20u);
}

TEST_F(CliTest, APathFilesFirstStepLastsItsOwnSpacing) {
  auto p = path::generate("sine", {4.0, 0.2});
  ASSERT_TRUE(p.ok());
  std::ostringstream ss;
  io::write_path(ss, *p);
  const std::string file = tmp_.file("sine_02.csv");
  write_file(file, ss.str());
  const auto plan_csv = [&](const std::vector<std::string>& extra, const std::string& out) {
    std::vector<std::string> args{"plan", "--robot", "husky_ur5e", "--path-file", file, "--csv", out, "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = cli(args);
    EXPECT_EQ(r.exit_code, kOk) << r.err;
    std::istringstream in(read_file(out));
    return io::read_trajectory(in, model::husky_ur5e(), out).value();
  };
  const auto unset = plan_csv({}, tmp_.file("unset.csv"));
  const auto dt02 = plan_csv({"--dt", "0.2"}, tmp_.file("dt02.csv"));
  const auto dt01 = plan_csv({"--dt", "0.1"}, tmp_.file("dt01.csv"));
  ASSERT_EQ(unset.size(), dt02.size());
  for (std::size_t i = 0; i < unset.size(); ++i) EXPECT_EQ(unset[i].u, dt02[i].u) << "step " << i;
  EXPECT_NE(unset[0].world_T_base.translation(), dt01[0].world_T_base.translation());
  EXPECT_TRUE(contains(cli({"plan", "--help"}).out, "the file's own spacing"));
}

TEST_F(CliTest, AModelWhoseZeroIsOutsideItsLimitsPlansWithoutAPosture) {
  model::RobotModel m = model::husky_ur5e();
  m.name = "elbow_limited";
  m.variables[4].position = {0.5, 2.5};  // elbow: zero is outside
  const std::string file = tmp_.file("elbow_limited.json");
  write_file(file, convert::model_to_json(convert::to_proto(m)));
  ASSERT_EQ(cli({"robot", "put", file}).exit_code, kOk);
  const auto r = cli({"plan", "--robot", "elbow_limited", "--path", "sine", "--duration", "2", "--start-u",
                      "0,0,0,0,1.2,0,0,0", "-q"});
  EXPECT_EQ(r.exit_code, kOk) << r.err;
  // A bad posture is named as the flag, not as the proto field.
  const auto bad = cli({"plan", "--robot", "elbow_limited", "--path", "sine", "--duration", "2", "--posture",
                        "0,0,0,0,0,0,0,0", "-q"});
  EXPECT_EQ(bad.exit_code, kUsage) << bad.err;
  EXPECT_TRUE(contains(bad.err, "--posture[4] (elbow)")) << bad.err;
  EXPECT_FALSE(contains(bad.err, "options.")) << bad.err;
}

TEST_F(CliTest, PlanSaysWhyStepsDidNotConverge) {
  const std::string csv = tmp_.file("limits.csv");
  const auto r = cli({"plan", "--robot", "husky_ur5e_limits", "--path", "sine", "--duration", "4", "--csv", csv, "-q"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "steps not converged, by reason:")) << r.out;
  EXPECT_TRUE(contains(r.out, "at bounds: base_v:velocity:upper")) << r.out;
  EXPECT_TRUE(contains(r.out, "not converged in steady state")) << r.out;
  std::istringstream in(read_file(csv));
  const auto steps = io::read_trajectory(in, model::husky_ur5e_limits(), csv);
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  EXPECT_FALSE(steps->front().active_bounds.empty()) << "the first step drives at its bound";
}

TEST_F(CliTest, PlanWithLookaheadStatesTheHorizonAndPlansWhatTheCorePlans) {
  const std::string csv = tmp_.file("lookahead.csv");
  const auto r = cli({"plan", "--robot", "holonomic_ur5e", "--path", "vertical_helix", "--duration", "2",
                      "--lookahead", "5", "--csv", csv, "-q"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "lookahead 5: horizon 1 to 5 steps")) << r.out;
  std::istringstream in(read_file(csv));
  auto steps = io::read_trajectory(in, model::holonomic_ur5e(), csv);
  ASSERT_TRUE(steps.ok()) << steps.error().message;
  const auto local = in_process_plan("holonomic_ur5e", "vertical_helix", 2.0, 0.1, 5);
  const auto greedy = in_process_plan("holonomic_ur5e", "vertical_helix", 2.0, 0.1);
  ASSERT_EQ(steps->size(), local.size());
  bool differs_from_greedy = false;
  for (std::size_t i = 0; i < local.size(); ++i) {
    EXPECT_EQ((*steps)[i].u, local[i].u) << "step " << i;
    differs_from_greedy = differs_from_greedy || (*steps)[i].u != greedy[i].u;
  }
  EXPECT_TRUE(differs_from_greedy) << "--lookahead 5 planned the greedy plan";
  // The default is greedy, and says so.
  const auto plain = cli({"plan", "--robot", "holonomic_ur5e", "--path", "vertical_helix", "--duration", "1", "-q"});
  ASSERT_EQ(plain.exit_code, kOk) << plain.err;
  EXPECT_TRUE(contains(plain.out, "lookahead 1 (greedy)")) << plain.out;
}

TEST_F(CliTest, SingularityMarginKeepsTheWristOffItsSingularity) {
  // The holonomic sine's greedy plan sits on the UR5e's wrist singularity (wrist_2 = 0); with the
  // margin on, the server's plan keeps wrist_2 away from it after the transient.
  const auto min_wrist_2 = [&](const std::vector<std::string>& extra) {
    const std::string csv = tmp_.file("singularity.csv");
    std::vector<std::string> args{"plan", "--robot", "holonomic_ur5e", "--path", "sine", "--duration", "5",
                                  "--csv", csv, "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = cli(args);
    EXPECT_EQ(r.exit_code, kOk) << r.err;
    std::istringstream in(read_file(csv));
    const auto m = model::holonomic_ur5e();
    const auto steps = io::read_trajectory(in, m, csv);
    EXPECT_TRUE(steps.ok()) << steps.error().message;
    int wrist_2 = -1;
    for (int i = 0; i < m.num_variables(); ++i)
      if (m.variables[static_cast<std::size_t>(i)].name == "wrist_2") wrist_2 = i;
    double lowest = std::numeric_limits<double>::infinity();
    if (steps.ok() && wrist_2 >= 0)
      for (const auto& s : *steps)
        if (s.t >= 2.0) lowest = std::min(lowest, std::abs(s.u(wrist_2)));
    return lowest;
  };
  EXPECT_LT(min_wrist_2({}), 0.05);
  EXPECT_GE(min_wrist_2({"--singularity-weight", "1000", "--singularity-margin", "0.1"}), 0.05);
  const auto bad = cli({"plan", "--robot", "holonomic_ur5e", "--path", "sine", "--singularity-weight", "-1", "-q"});
  EXPECT_EQ(bad.exit_code, kUsage) << bad.err;
  EXPECT_TRUE(contains(bad.err, "--singularity-weight")) << bad.err;
}

TEST_F(CliTest, LookaheadWithAnNloptAlgorithmIsAUsageErrorNamingTheFlag) {
  const auto r = cli({"plan", "--robot", "husky_ur5e", "--path", "sine", "--duration", "1", "--lookahead", "3",
                      "--algorithm", "slsqp", "-q"});
  EXPECT_EQ(r.exit_code, kUsage) << r.err;
  EXPECT_TRUE(contains(r.err, "--lookahead: lookahead 3 needs algorithm newton")) << r.err;
  EXPECT_FALSE(contains(r.err, "options.")) << r.err;
}

TEST_F(CliTest, HealthExitsZeroWhenServing) {
  const auto r = cli({"health"});
  EXPECT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "SERVING")) << r.out;
  const auto unknown = cli({"health", "--service", "no.such.Service"});
  EXPECT_EQ(unknown.exit_code, kFailure) << unknown.out;
  EXPECT_TRUE(contains(unknown.out, "SERVICE_UNKNOWN")) << unknown.out;
}

TEST_F(CliTest, RobotImportLocallyAndThroughTheServer) {
  const std::string urdf = urdf_file("husky_ur5e.urdf");
  const std::string out = tmp_.file("husky.json");
  const auto local = run_cli({"--server", "127.0.0.1:1", "robot", "import", urdf, "--name", "cli_husky",
                              "--base-link", "base_link", "--base-kind", "differential_drive", "--base-limits",
                              "-1:1,-0.5:0.5", "--output", out});
  ASSERT_EQ(local.exit_code, kOk) << local.err;  // no server needed (127.0.0.1:1 is not one)
  auto msg = convert::model_from_json(read_file(out), out);
  ASSERT_TRUE(msg.ok()) << msg.error().message;
  auto m = convert::model_from_proto(*msg);
  ASSERT_TRUE(m.ok()) << m.error().message;
  model::RobotModel imported = **m;
  EXPECT_EQ(imported.name, "cli_husky");
  EXPECT_EQ(imported.num_joints(), 6);
  EXPECT_EQ(imported.variables[1].velocity.upper, 0.5);
  // Uploaded: the server imports the same model.
  const auto up = cli({"robot", "import", urdf, "--name", "cli_husky", "--base-link", "base_link", "--base-kind",
                       "differential_drive", "--base-limits", "-1:1,-0.5:0.5"});
  ASSERT_EQ(up.exit_code, kOk) << up.err;
  const auto json = cli({"robot", "show", "cli_husky", "--json"});
  ASSERT_EQ(json.exit_code, kOk);
  auto remote = convert::model_from_proto(*convert::model_from_json(json.out));
  ASSERT_TRUE(remote.ok());
  imported.description = (*remote)->description;
  EXPECT_TRUE(same_model(**remote, imported));
  EXPECT_EQ(cli({"robot", "delete", "cli_husky"}).exit_code, kOk);
  // Rejections name the problem.
  const auto bad_link = run_cli({"robot", "import", urdf, "--base-link", "no_such_link", "--output", out});
  EXPECT_EQ(bad_link.exit_code, kBadFile) << bad_link.err;
  EXPECT_TRUE(contains(bad_link.err, "no_such_link")) << bad_link.err;
  const auto limits = run_cli({"robot", "import", urdf, "--base-kind", "holonomic", "--base-limits", "1,1", "--output", out});
  EXPECT_EQ(limits.exit_code, kUsage) << limits.err;
  EXPECT_TRUE(contains(limits.err, "expected 3 intervals")) << limits.err;
}

TEST_F(CliTest, PlanBatchWritesOneCsvPerPathAndReportsFailures) {
  const std::string in_dir = tmp_.file("paths"), out_dir = tmp_.file("out");
  std::filesystem::create_directories(in_dir);
  const std::vector<std::string> names{"sine", "vertical_helix", "horizontal_helix"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto p = path::generate(names[i], {2.0, 0.1});
    ASSERT_TRUE(p.ok());
    std::ostringstream ss;
    io::write_path(ss, *p);
    write_file(in_dir + "/" + names[i] + ".csv", ss.str());
  }
  const std::string summary = tmp_.file("summary.csv");
  const auto ok = cli({"plan-batch", "--robot", "husky_ur5e", "--path-dir", in_dir, "--out-dir", out_dir,
                       "--parallel", "2", "--summary", summary});
  ASSERT_EQ(ok.exit_code, kOk) << ok.err << ok.out;
  EXPECT_TRUE(contains(ok.out, "3 of 3 paths planned, 0 failed")) << ok.out;
  for (const auto& n : names) {
    std::istringstream in(read_file(out_dir + "/" + n + ".csv"));
    auto steps = io::read_trajectory(in, model::husky_ur5e(), n);
    ASSERT_TRUE(steps.ok()) << n << ": " << steps.error().message;
    EXPECT_EQ(steps->size(), 20u);
  }
  EXPECT_TRUE(contains(read_file(summary), "sine.csv,ok,cli-replica")) << read_file(summary);
  EXPECT_TRUE(contains(ok.out, "lookahead 1 (greedy)")) << ok.out;
  const std::string look_out = tmp_.file("look_out");
  const auto look = cli({"plan-batch", "--robot", "husky_ur5e", "--path-dir", in_dir, "--out-dir", look_out,
                         "--lookahead", "4", "-q"});
  ASSERT_EQ(look.exit_code, kOk) << look.err << look.out;
  EXPECT_TRUE(contains(look.out, "lookahead 4 (the horizon shrinks over each path's last steps)")) << look.out;
  {
    std::istringstream in(read_file(look_out + "/sine.csv"));
    auto steps = io::read_trajectory(in, model::husky_ur5e(), "sine");
    ASSERT_TRUE(steps.ok()) << steps.error().message;
    std::istringstream greedy_in(read_file(out_dir + "/sine.csv"));
    auto greedy = io::read_trajectory(greedy_in, model::husky_ur5e(), "greedy sine");
    ASSERT_TRUE(greedy.ok()) << greedy.error().message;
    // The core's plan of the same file (the path as the CLI read it, quaternions and all): the
    // same plan bit for bit. (Against the generated path, before its CSV round trip, the match
    // would be to round-off only, and where a start-transient step ends at its iteration cap a
    // lookahead plan amplifies round-off: 1.5e-3 rad at step 1 here.)
    auto file_path = io::read_path_file(in_dir + "/sine.csv");
    ASSERT_TRUE(file_path.ok()) << file_path.error().message;
    const auto m = *model::make_shared_model(model::husky_ur5e());
    optim::PlannerOptions o;
    o.lookahead = 4;
    const auto planned = optim::plan_all(m, *file_path, o, optim::zero_state(*m));
    ASSERT_TRUE(planned.ok()) << planned.error().message;
    const auto& local = *planned;
    ASSERT_EQ(steps->size(), local.size());
    ASSERT_EQ(greedy->size(), local.size());
    double from_greedy = 0.0;
    for (std::size_t i = 0; i < local.size(); ++i) {
      EXPECT_EQ((*steps)[i].u, local[i].u) << "step " << i;
      from_greedy = std::max(from_greedy, ((*steps)[i].u - (*greedy)[i].u).lpNorm<Eigen::Infinity>());
    }
    EXPECT_GT(from_greedy, 1e-3) << "--lookahead 4 planned the greedy plan";
  }

  // A bad file fails, is reported, and makes the exit code non-zero; the others still succeed.
  write_file(in_dir + "/zz_broken.csv", "t,x,y,z,qw,qx,qy,qz\n0,1,2\n");
  const auto partial = cli({"plan-batch", "--robot", "husky_ur5e", "--path-dir", in_dir, "--out-dir", out_dir});
  EXPECT_EQ(partial.exit_code, kFailure) << partial.out;
  EXPECT_TRUE(contains(partial.out, "3 of 4 paths planned, 1 failed")) << partial.out;
  EXPECT_TRUE(contains(partial.out, "FAILED")) << partial.out;
  EXPECT_TRUE(contains(partial.out, "zz_broken.csv:2")) << partial.out;

  // A path out of the arm's reach after the start: planned, but not ok in the steady state.
  const std::string far_dir = tmp_.file("far"), far_out = tmp_.file("far_out");
  std::filesystem::create_directories(far_dir);
  path::Path far = *path::generate("sine", {3.0, 0.1});
  for (auto& tp : far) tp.pose.translation().z() += 5.0;
  std::ostringstream ss;
  io::write_path(ss, far);
  write_file(far_dir + "/far.csv", ss.str());
  const std::string far_summary = tmp_.file("far_summary.csv");
  const auto lenient = cli({"plan-batch", "--robot", "husky_ur5e", "--path-dir", far_dir, "--out-dir", far_out,
                            "--summary", far_summary});
  EXPECT_EQ(lenient.exit_code, kOk) << lenient.out;
  EXPECT_TRUE(contains(lenient.out, "UNCONV")) << lenient.out;
  EXPECT_FALSE(contains(lenient.out, "ok     far.csv")) << lenient.out;
  EXPECT_TRUE(contains(read_file(far_summary), "far.csv,unconverged,")) << read_file(far_summary);
  const auto strict = cli({"plan-batch", "--robot", "husky_ur5e", "--path-dir", far_dir, "--out-dir", far_out,
                           "--fail-on-unconverged"});
  EXPECT_EQ(strict.exit_code, 9) << strict.out;
}

TEST_F(CliTest, InterruptCancelsThePlanOnTheServer) {
  // 40,000 steps: far longer than the time to see the first progress lines.
  Child plan = Child::start({SLITHERS_CLI_BIN, "--server", server(), "plan", "--robot", "husky_ur5e", "--path",
                             "vertical_helix", "--dt", "0.0005"},
                            tmp_.path());
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (!contains(plan.out(), "step 100/40000") && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(contains(plan.out(), "step 100/40000")) << plan.err();
  EXPECT_EQ(plan.wait(SIGINT), 130) << plan.err();
  EXPECT_TRUE(contains(plan.err(), "interrupted")) << plan.err();
  EXPECT_FALSE(contains(plan.out(), "step 40000/40000"));
  // The server stopped solving: its call ends (no plan left in progress).
  EXPECT_TRUE(server_->wait_idle(std::chrono::seconds(60)));
}

TEST_F(CliTest, PlanReportAndReportFromCsv) {
  const std::string csv = tmp_.file("t.csv"), html = tmp_.file("plan.html"), html2 = tmp_.file("again.html");
  const auto r = cli({"plan", "--robot", "husky_ur5e", "--path", "vertical_helix", "--duration", "3", "--csv", csv,
                      "--report", html, "-q"});
  ASSERT_EQ(r.exit_code, kOk) << r.err;
  const std::string page = read_file(html);
  EXPECT_TRUE(contains(page, "<svg")) << "no SVG in the report";
  EXPECT_TRUE(contains(page, "husky_ur5e"));
  const auto again = cli({"report", csv, "--robot", "husky_ur5e", "-o", html2});
  ASSERT_EQ(again.exit_code, kOk) << again.err;
  EXPECT_TRUE(contains(read_file(html2), "<svg"));
  // Locally with a model file, without a server.
  const std::string model_file = tmp_.file("husky.json");
  write_file(model_file, convert::model_to_json(convert::to_proto(model::husky_ur5e())));
  const auto local = run_cli({"--server", "127.0.0.1:1", "report", csv, "--model", model_file, "-o", html2});
  EXPECT_EQ(local.exit_code, kOk) << local.err;
  // The CSV does not fit another model: a clear error.
  const auto wrong = cli({"report", csv, "--robot", "holonomic_ur5e", "-o", html2});
  EXPECT_EQ(wrong.exit_code, kBadFile) << wrong.err;

  // A plan from a moving start: report of its CSV with the same --start-u agrees with plan --report.
  const std::string moving = tmp_.file("moving.csv"), html3 = tmp_.file("moving.html"), html4 = tmp_.file("m2.html");
  const std::string start_u = "0,4.9,0,0,0,0,0,0";
  ASSERT_EQ(cli({"plan", "--robot", "husky_ur5e", "--path", "sine", "--duration", "2", "--start-u", start_u,
                 "--csv", moving, "--report", html3, "-q"})
                .exit_code,
            kOk);
  const auto with_start = cli({"report", moving, "--robot", "husky_ur5e", "--start-u", start_u, "-o", html4});
  ASSERT_EQ(with_start.exit_code, kOk) << with_start.err;
  const auto violations = [](const std::string& html_text) {
    const auto at = html_text.find("Steps with a bound violation");
    return at == std::string::npos ? std::string() : html_text.substr(at, 200);
  };
  EXPECT_FALSE(violations(read_file(html3)).empty());
  EXPECT_EQ(violations(read_file(html4)), violations(read_file(html3)));
  const auto wrong_count = cli({"report", moving, "--robot", "husky_ur5e", "--start-u", "0,1", "-o", html4});
  EXPECT_EQ(wrong_count.exit_code, kUsage) << wrong_count.err;
  EXPECT_TRUE(contains(wrong_count.err, "--start-u: expected 8 values")) << wrong_count.err;
}

}  // namespace
}  // namespace slithers::testing
