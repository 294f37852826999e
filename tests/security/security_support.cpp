#include "security_support.hpp"

#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "slithers/convert/convert.hpp"
#include "slithers/core/model/robot_model.hpp"

namespace slithers::testing {
namespace {

namespace fs = std::filesystem;

/// Runs openssl with `args`; returns "" or the failure text.
std::string openssl(const std::vector<std::string>& args) {
  std::vector<std::string> argv{SLITHERS_OPENSSL_BIN};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = run_process(argv);
  if (r.exit_code == 0) return {};
  std::string cmd;
  for (const auto& a : args) cmd += " " + a;
  return "openssl" + cmd + " exited " + std::to_string(r.exit_code) + ": " + r.err;
}

std::string make_ca(const std::string& dir, const std::string& stem, const std::string& cn) {
  write_file(dir + "/" + stem + ".cnf",
             "[req]\ndistinguished_name = dn\nprompt = no\nx509_extensions = v3_ca\n[dn]\nCN = " + cn +
                 "\n[v3_ca]\nbasicConstraints = critical,CA:TRUE\nkeyUsage = critical,keyCertSign,cRLSign\n"
                 "subjectKeyIdentifier = hash\n");
  return openssl({"req", "-x509", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
                  "-keyout", dir + "/" + stem + ".key", "-out", dir + "/" + stem + ".crt", "-days", "3", "-config",
                  dir + "/" + stem + ".cnf"});
}

std::string make_leaf(const std::string& dir, const std::string& stem, const std::string& ca, const std::string& cn,
                      const std::string& extensions, int serial) {
  write_file(dir + "/" + stem + ".cnf", "[req]\ndistinguished_name = dn\nprompt = no\n[dn]\nCN = " + cn + "\n");
  write_file(dir + "/" + stem + ".ext", extensions);
  if (auto e = openssl({"req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes",
                        "-keyout", dir + "/" + stem + ".key", "-out", dir + "/" + stem + ".csr", "-config",
                        dir + "/" + stem + ".cnf"});
      !e.empty())
    return e;
  return openssl({"x509", "-req", "-in", dir + "/" + stem + ".csr", "-CA", dir + "/" + ca + ".crt", "-CAkey",
                  dir + "/" + ca + ".key", "-set_serial", std::to_string(serial), "-days", "3", "-out",
                  dir + "/" + stem + ".crt", "-extfile", dir + "/" + stem + ".ext"});
}

Pki generate(const std::string& dir) {
  Pki p;
  p.dir = dir;
  if (std::string(SLITHERS_OPENSSL_BIN).empty()) {
    p.error = "the openssl command was not found at configure time";
    return p;
  }
  const std::string server_ext =
      "basicConstraints = CA:FALSE\nkeyUsage = critical,digitalSignature,keyEncipherment\n"
      "extendedKeyUsage = serverAuth\nsubjectAltName = IP:127.0.0.1,DNS:localhost\n";
  const std::string client_ext =
      "basicConstraints = CA:FALSE\nkeyUsage = critical,digitalSignature\nextendedKeyUsage = clientAuth\n";
  for (const std::string& e :
       {make_ca(dir, "ca", "slithers test CA"), make_leaf(dir, "server", "ca", "localhost", server_ext, 2),
        make_leaf(dir, "client", "ca", "slithers test client", client_ext, 3),
        make_ca(dir, "other_ca", "unrelated test CA"),
        make_leaf(dir, "other_client", "other_ca", "unrelated client", client_ext, 4)}) {
    if (!e.empty()) {
      p.error = e;
      return p;
    }
  }
  p.ca = dir + "/ca.crt";
  p.server_cert = dir + "/server.crt";
  p.server_key = dir + "/server.key";
  p.client_cert = dir + "/client.crt";
  p.client_key = dir + "/client.key";
  p.other_ca = dir + "/other_ca.crt";
  p.other_client_cert = dir + "/other_client.crt";
  p.other_client_key = dir + "/other_client.key";
  return p;
}

void add_auth(grpc::ClientContext& ctx, const std::optional<std::string>& authorization) {
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  if (authorization) ctx.AddMetadata("authorization", *authorization);
}

}  // namespace

const Pki& pki() {
  static TempDir dir;
  static const Pki p = generate(dir.path());
  return p;
}

server::ServerConfig base_config(const std::string& model_dir) {
  server::ServerConfig c;
  c.listen = "127.0.0.1:0";
  c.model_dir = model_dir;
  c.log_level = "error";
  c.replica_id = "sec-test";
  c.grace_seconds = 1.0;
  return c;
}

std::unique_ptr<server::Server> start_server(const server::ServerConfig& config) {
  auto s = server::Server::start(config);
  if (!s) {
    ADD_FAILURE() << "server did not start: " << s.error().message;
    return nullptr;
  }
  return std::move(s).value();
}

std::string address_of(const server::Server& s) { return "127.0.0.1:" + std::to_string(s.port()); }

client::Options client_options_for(int port) {
  client::Options o;
  o.target = "127.0.0.1:" + std::to_string(port);
  o.call_timeout = std::chrono::seconds(10);
  o.plan_timeout = std::chrono::seconds(60);
  o.retry.max_attempts = 1;
  return o;
}

std::unique_ptr<v1::PlannerService::Stub> plaintext_stub(int port) {
  return v1::PlannerService::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
}

void write_file(const std::string& path, const std::string& text, unsigned mode) {
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
  }
  ::chmod(path.c_str(), static_cast<mode_t>(mode));
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const auto rel = fs::relative(it->path(), dir).string();
    out[rel] = it->is_regular_file() ? read_file(it->path().string()) : std::string("<dir>");
  }
  return out;
}

v1::RobotModel model_named(const std::string& name) {
  v1::RobotModel m = convert::to_proto(model::husky_ur5e());
  m.set_name(name);
  return m;
}

grpc::Status put_robot(v1::PlannerService::Stub& stub, const v1::RobotModel& model,
                       const std::optional<std::string>& authorization) {
  grpc::ClientContext ctx;
  add_auth(ctx, authorization);
  v1::PutRobotRequest req;
  *req.mutable_model() = model;
  v1::PutRobotResponse resp;
  return stub.PutRobot(&ctx, req, &resp);
}

grpc::Status delete_robot(v1::PlannerService::Stub& stub, const std::string& name,
                          const std::optional<std::string>& authorization) {
  grpc::ClientContext ctx;
  add_auth(ctx, authorization);
  v1::DeleteRobotRequest req;
  req.set_name(name);
  v1::DeleteRobotResponse resp;
  return stub.DeleteRobot(&ctx, req, &resp);
}

grpc::Status list_robots(v1::PlannerService::Stub& stub, const std::optional<std::string>& authorization,
                         v1::ListRobotsResponse* out) {
  grpc::ClientContext ctx;
  add_auth(ctx, authorization);
  v1::ListRobotsResponse resp;
  const auto st = stub.ListRobots(&ctx, v1::ListRobotsRequest{}, &resp);
  if (out) *out = resp;
  return st;
}

grpc::Status short_plan(v1::PlannerService::Stub& stub, const std::optional<std::string>& authorization) {
  grpc::ClientContext ctx;
  add_auth(ctx, authorization);
  v1::PlanRequest req;
  req.set_robot_name("husky_ur5e");
  auto* g = req.mutable_path()->mutable_generator();
  g->set_name("sine");
  g->set_duration(2.0);
  g->set_dt(0.1);
  auto reader = stub.Plan(&ctx, req);
  v1::PlanResponse resp;
  while (reader->Read(&resp)) {
  }
  return reader->Finish();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace slithers::testing
