// The `slithers` CLI against a slithers-server subprocess with TLS, mutual TLS and tokens: the
// TLS and token options work end to end, and failures give the documented exit codes.
#include <signal.h>

#include <gtest/gtest.h>

#include "security_support.hpp"
#include "slithers/convert/convert.hpp"

namespace slithers::testing {
namespace {

constexpr int kOk = 0, kUnreachable = 3, kRejected = 5, kBadFile = 6;
constexpr const char* kWriteToken = "cli-write-token-0123456789";
constexpr const char* kReadToken = "cli-read-token-0123456789";

class CliSecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SLITHERS_REQUIRE_PKI();
    write_file(dir_.file("tokens"), std::string(kWriteToken) + " write\n" + kReadToken + " read\n");
    write_file(dir_.file("write.token"), std::string(kWriteToken) + "\n");
    write_file(dir_.file("read.token"), std::string("# read-only\n") + kReadToken + "\n");
    write_file(dir_.file("model.json"), convert::model_to_json(model_named("cli_bot")));
  }
  void start(bool mutual, const std::string& scope = "writes") {
    std::vector<std::string> flags{"--tls-cert", pki().server_cert, "--tls-key", pki().server_key,
                                   "--auth-token-file", dir_.file("tokens"), "--auth-scope", scope,
                                   "--model-dir", dir_.file("models")};
    if (mutual) flags.insert(flags.end(), {"--tls-client-ca", pki().ca});
    server_ = ServerProcess::start("sec-cli", dir_.path(), flags);
  }
  /// The CLI with --server, --tls-ca and `extra` global flags, then `args`.
  ProcessResult cli(const std::vector<std::string>& extra, const std::vector<std::string>& args) {
    std::vector<std::string> all{"--server", server_.address(), "--timeout", "10", "--retries", "0"};
    all.insert(all.end(), extra.begin(), extra.end());
    all.insert(all.end(), args.begin(), args.end());
    return run_cli(all);
  }
  TempDir dir_;
  ServerProcess server_;
};

TEST_F(CliSecurityTest, TlsAndTokenEndToEnd) {
  start(false);
  const std::vector<std::string> tls{"--tls-ca", pki().ca};
  auto r = cli(tls, {"health"});
  EXPECT_EQ(r.exit_code, kOk) << r.out << r.err;
  r = cli({"--tls-ca", pki().ca, "--token-file", dir_.file("write.token")}, {"robot", "put", dir_.file("model.json")});
  ASSERT_EQ(r.exit_code, kOk) << r.out << r.err;
  r = cli(tls, {"robots"});
  EXPECT_EQ(r.exit_code, kOk) << r.err;
  EXPECT_TRUE(contains(r.out, "cli_bot")) << r.out;
  r = cli(tls, {"plan", "--robot", "cli_bot", "--path", "sine", "--duration", "2"});
  EXPECT_EQ(r.exit_code, kOk) << r.out << r.err;
  // The token from the environment.
  std::vector<std::string> argv{"/usr/bin/env", std::string("SLITHERS_TOKEN=") + kWriteToken, SLITHERS_CLI_BIN,
                                "--server", server_.address(), "--tls-ca", pki().ca, "robot", "delete", "cli_bot"};
  r = run_process(argv);
  EXPECT_EQ(r.exit_code, kOk) << r.out << r.err;
  r = cli(tls, {"robots"});
  EXPECT_FALSE(contains(r.out, "cli_bot")) << r.out;
  // The TLS options from the environment.
  r = run_process({"/usr/bin/env", "SLITHERS_TLS_CA=" + pki().ca, "SLITHERS_TLS_SERVER_NAME=localhost",
                   SLITHERS_CLI_BIN, "--server", server_.address(), "health"});
  EXPECT_EQ(r.exit_code, kOk) << r.out << r.err;
}

TEST_F(CliSecurityTest, AuthFailuresExitFiveWithAHint) {
  start(false);
  const std::vector<std::string> tls{"--tls-ca", pki().ca};
  auto r = cli(tls, {"robot", "put", dir_.file("model.json")});
  EXPECT_EQ(r.exit_code, kRejected) << r.err;
  EXPECT_TRUE(contains(r.err, "UNAUTHENTICATED") && contains(r.err, "--token-file")) << r.err;
  r = cli({"--tls-ca", pki().ca, "--token-file", dir_.file("read.token")}, {"robot", "put", dir_.file("model.json")});
  EXPECT_EQ(r.exit_code, kRejected) << r.err;
  EXPECT_TRUE(contains(r.err, "PERMISSION_DENIED")) << r.err;
  EXPECT_FALSE(contains(r.err, kReadToken)) << r.err;
  write_file(dir_.file("wrong.token"), "this-token-is-not-known-here\n");
  r = cli({"--tls-ca", pki().ca, "--token-file", dir_.file("wrong.token")}, {"robot", "delete", "husky_ur5e"});
  EXPECT_EQ(r.exit_code, kRejected) << r.err;
  EXPECT_TRUE(contains(r.err, "UNAUTHENTICATED")) << r.err;
  EXPECT_FALSE(contains(r.err, "this-token-is-not")) << r.err;
  r = cli(tls, {"robots"});
  EXPECT_FALSE(contains(r.out, "cli_bot")) << r.out;
}

TEST_F(CliSecurityTest, TlsFailuresAndBadFiles) {
  start(false);
  auto r = cli({}, {"robots"});  // plaintext against TLS
  EXPECT_EQ(r.exit_code, kUnreachable) << r.err;
  EXPECT_TRUE(contains(r.err, "--tls-ca")) << r.err;  // the hint
  r = cli({"--tls-ca", pki().other_ca}, {"robots"});
  EXPECT_EQ(r.exit_code, kUnreachable) << r.err;
  r = cli({"--tls-ca", dir_.file("absent.pem")}, {"robots"});
  EXPECT_EQ(r.exit_code, kBadFile) << r.err;
  EXPECT_TRUE(contains(r.err, "--tls-ca")) << r.err;
  r = cli({"--tls-ca", pki().ca, "--token-file", dir_.file("absent.token")}, {"robots"});
  EXPECT_EQ(r.exit_code, kBadFile) << r.err;
  EXPECT_TRUE(contains(r.err, "--token-file")) << r.err;
  r = cli({"--tls-ca", pki().ca, "--tls-cert", pki().client_cert}, {"robots"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--tls-key")) << r.err;
}

TEST_F(CliSecurityTest, MutualTlsAndScopeAll) {
  start(true, "all");
  const std::vector<std::string> mtls{"--tls-ca", pki().ca, "--tls-cert", pki().client_cert, "--tls-key",
                                      pki().client_key};
  auto with_token = mtls;
  with_token.insert(with_token.end(), {"--token-file", dir_.file("read.token")});
  auto r = cli(with_token, {"robots"});
  EXPECT_EQ(r.exit_code, kOk) << r.err;
  r = cli(with_token, {"plan", "--robot", "husky_ur5e", "--path", "sine", "--duration", "2"});
  EXPECT_EQ(r.exit_code, kOk) << r.out << r.err;
  r = cli(mtls, {"robots"});  // scope all: a token is needed for reads too
  EXPECT_EQ(r.exit_code, kRejected) << r.err;
  r = cli(mtls, {"health"});  // health stays open
  EXPECT_EQ(r.exit_code, kOk) << r.err;
  r = cli({"--tls-ca", pki().ca, "--token-file", dir_.file("read.token")}, {"robots"});  // no client certificate
  EXPECT_EQ(r.exit_code, kUnreachable) << r.err;
  r = cli({"--tls-ca", pki().ca, "--tls-cert", pki().other_client_cert, "--tls-key", pki().other_client_key,
           "--token-file", dir_.file("read.token")},
          {"robots"});
  EXPECT_EQ(r.exit_code, kUnreachable) << r.err;
}

}  // namespace
}  // namespace slithers::testing
