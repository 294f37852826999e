#pragma once
/// Helpers of the security tests: a test PKI generated with the openssl command (a CA, a server
/// certificate for 127.0.0.1 and localhost, a client certificate, and an unrelated CA with its own
/// client certificate), in-process servers on 127.0.0.1:0, files and directory snapshots.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "process.hpp"
#include "slithers/client/client.hpp"
#include "slithers/server/config.hpp"
#include "slithers/server/server.hpp"
#include "slithers/v1/planner.grpc.pb.h"

namespace slithers::testing {

namespace v1 = ::slithers::v1;

/// PEM files of the test PKI (generated once per test binary, removed at exit).
struct Pki {
  std::string error;  ///< why generation failed (empty: ok)
  std::string dir;
  std::string ca, server_cert, server_key, client_cert, client_key;
  std::string other_ca, other_client_cert, other_client_key;
};
const Pki& pki();

/// Fails the test when the PKI could not be generated (openssl missing: scripts/install-deps.sh
/// test installs it) and says why. A missing tool is a failure, never a skip.
#define SLITHERS_REQUIRE_PKI()                                                    \
  do {                                                                            \
    ASSERT_TRUE(::slithers::testing::pki().error.empty())                         \
        << "test PKI unavailable: " << ::slithers::testing::pki().error;          \
  } while (false)

/// 127.0.0.1:0, quiet logs, replica "sec-test".
server::ServerConfig base_config(const std::string& model_dir = {});
/// Server::start, with ADD_FAILURE and nullptr on error.
std::unique_ptr<server::Server> start_server(const server::ServerConfig& config);
std::string address_of(const server::Server& s);

/// Client options for 127.0.0.1:port, 10 s deadlines, no retries.
client::Options client_options_for(int port);

/// A plaintext channel and stub to 127.0.0.1:port.
std::unique_ptr<v1::PlannerService::Stub> plaintext_stub(int port);

/// Writes `text` to `path` with `mode`.
void write_file(const std::string& path, const std::string& text, unsigned mode = 0600);
std::string read_file(const std::string& path);

/// Every regular file under `dir` (relative path -> contents), recursively.
std::map<std::string, std::string> snapshot(const std::string& dir);

/// A valid model proto (the built-in husky_ur5e's) renamed to `name`.
v1::RobotModel model_named(const std::string& name);

/// A unary call with an optional `authorization` metadata value.
grpc::Status put_robot(v1::PlannerService::Stub& stub, const v1::RobotModel& model,
                       const std::optional<std::string>& authorization);
grpc::Status delete_robot(v1::PlannerService::Stub& stub, const std::string& name,
                          const std::optional<std::string>& authorization);
grpc::Status list_robots(v1::PlannerService::Stub& stub, const std::optional<std::string>& authorization,
                         v1::ListRobotsResponse* out = nullptr);
/// A short Plan (2 s of the sine path) read to the end; its final status.
grpc::Status short_plan(v1::PlannerService::Stub& stub, const std::optional<std::string>& authorization);

bool contains(const std::string& text, const std::string& part);

}  // namespace slithers::testing
