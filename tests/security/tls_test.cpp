// TLS and mutual TLS: connections succeed with the right certificates and fail (UNAVAILABLE) with
// the wrong ones; bad certificate/key flags give clear start-up errors naming the flag.
#include <gtest/gtest.h>

#include <csignal>

#include "security_support.hpp"
#include "slithers/server/security.hpp"

namespace slithers::testing {
namespace {

server::ServerConfig tls_config(bool mutual) {
  auto c = base_config();
  c.tls_cert = pki().server_cert;
  c.tls_key = pki().server_key;
  if (mutual) c.tls_client_ca = pki().ca;
  return c;
}

/// list_robots through a client with options `o`: its error code (kOk on success).
Code list_code(const client::Options& o, std::string* message = nullptr) {
  auto c = client::Client::connect(o);
  if (!c) {
    if (message) *message = c.error().message;
    return c.error().code;
  }
  auto list = c->list_robots();
  if (list) {
    EXPECT_FALSE(list->empty());
    return Code::kOk;
  }
  if (message) *message = list.error().message;
  return list.error().code;
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SLITHERS_REQUIRE_PKI();
    server_ = start_server(tls_config(false));
    ASSERT_NE(server_, nullptr);
  }
  client::Options with_ca(const std::string& ca) const {
    auto o = client_options_for(server_->port());
    o.tls_ca_file = ca;
    return o;
  }
  std::unique_ptr<server::Server> server_;
};

TEST_F(TlsTest, RightCaConnectsByIpAndByName) {
  std::string msg;
  EXPECT_EQ(list_code(with_ca(pki().ca), &msg), Code::kOk) << msg;
  auto by_name = with_ca(pki().ca);
  by_name.target = "localhost:" + std::to_string(server_->port());
  EXPECT_EQ(list_code(by_name, &msg), Code::kOk) << msg;
}

TEST_F(TlsTest, WrongCaIsUnavailable) {
  EXPECT_EQ(list_code(with_ca(pki().other_ca)), Code::kUnavailable);
}

TEST_F(TlsTest, PlaintextClientIsUnavailable) {
  EXPECT_EQ(list_code(client_options_for(server_->port())), Code::kUnavailable);
  // The raw stub too: no plaintext call gets through.
  auto stub = plaintext_stub(server_->port());
  EXPECT_EQ(list_robots(*stub, std::nullopt).error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST_F(TlsTest, ServerNameOverride) {
  auto o = with_ca(pki().ca);
  o.tls_server_name = "localhost";  // in the SAN
  std::string msg;
  EXPECT_EQ(list_code(o, &msg), Code::kOk) << msg;
  o.tls_server_name = "planner.example.com";  // not in the SAN
  EXPECT_EQ(list_code(o), Code::kUnavailable);
}

TEST_F(TlsTest, ServerDoesNotRequireAClientCertificateWithoutClientCa) {
  auto o = with_ca(pki().ca);
  o.tls_cert_file = pki().other_client_cert;  // offered, not asked for: ignored
  o.tls_key_file = pki().other_client_key;
  std::string msg;
  EXPECT_EQ(list_code(o, &msg), Code::kOk) << msg;
}

TEST(TlsPlaintextServerTest, TlsClientAgainstPlaintextServerIsUnavailable) {
  SLITHERS_REQUIRE_PKI();
  auto s = start_server(base_config());
  ASSERT_NE(s, nullptr);
  auto o = client_options_for(s->port());
  o.tls_ca_file = pki().ca;
  EXPECT_EQ(list_code(o), Code::kUnavailable);
  EXPECT_EQ(list_code(client_options_for(s->port())), Code::kOk);
}

class MutualTlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SLITHERS_REQUIRE_PKI();
    server_ = start_server(tls_config(true));
    ASSERT_NE(server_, nullptr);
  }
  client::Options opts(const std::string& cert, const std::string& key) const {
    auto o = client_options_for(server_->port());
    o.tls_ca_file = pki().ca;
    o.tls_cert_file = cert;
    o.tls_key_file = key;
    return o;
  }
  std::unique_ptr<server::Server> server_;
};

TEST_F(MutualTlsTest, RightClientCertificateConnects) {
  std::string msg;
  EXPECT_EQ(list_code(opts(pki().client_cert, pki().client_key), &msg), Code::kOk) << msg;
}

TEST_F(MutualTlsTest, NoClientCertificateFails) {
  EXPECT_EQ(list_code(opts("", "")), Code::kUnavailable);
}

TEST_F(MutualTlsTest, ClientCertificateOfAnotherCaFails) {
  EXPECT_EQ(list_code(opts(pki().other_client_cert, pki().other_client_key)), Code::kUnavailable);
}

TEST_F(MutualTlsTest, ServerCertificateAsClientCertificateFails) {
  // Signed by the right CA but for serverAuth only: not a client certificate.
  EXPECT_EQ(list_code(opts(pki().server_cert, pki().server_key)), Code::kUnavailable);
}

// ----- start-up errors -----

/// Server::start's error message for `c` ("" if it started).
std::string start_error(const server::ServerConfig& c) {
  auto s = server::Server::start(c);
  return s ? std::string() : s.error().message;
}

TEST(TlsStartTest, MissingAndInvalidFilesNameTheFlag) {
  SLITHERS_REQUIRE_PKI();
  TempDir dir;
  const std::string garbage = dir.file("garbage.pem");
  write_file(garbage, "this is not PEM\n");
  const std::string broken = dir.file("broken.pem");
  write_file(broken, "-----BEGIN CERTIFICATE-----\nAAAA!!!!\n-----END CERTIFICATE-----\n");
  const std::string second_broken = dir.file("second_broken.pem");
  write_file(second_broken, read_file(pki().server_cert) + "-----BEGIN CERTIFICATE-----\nAAAA\n-----END CERTIFICATE-----\n");

  struct Case {
    std::string cert, key, ca, flag, words;
  };
  const auto& p = pki();
  for (const auto& k : std::vector<Case>{
           {dir.file("absent.pem"), p.server_key, "", "--tls-cert", "cannot read"},
           {p.server_cert, dir.file("absent.key"), "", "--tls-key", "cannot read"},
           {dir.path(), p.server_key, "", "--tls-cert", "not a regular file"},
           {garbage, p.server_key, "", "--tls-cert", "no valid PEM certificate"},
           {broken, p.server_key, "", "--tls-cert", "no valid PEM certificate"},
           {second_broken, p.server_key, "", "--tls-cert", "certificate 2 of 2"},
           {p.server_cert, garbage, "", "--tls-key", "not an unencrypted PEM private key"},
           {p.server_cert, p.server_cert, "", "--tls-key", "not an unencrypted PEM private key"},
           {p.server_cert, p.client_key, "", "--tls-key", "does not match"},
           {p.server_cert, p.server_key, garbage, "--tls-client-ca", "no valid PEM certificate"},
           {p.server_cert, p.server_key, dir.file("absent-ca.pem"), "--tls-client-ca", "cannot read"},
       }) {
    auto c = base_config();
    c.tls_cert = k.cert;
    c.tls_key = k.key;
    c.tls_client_ca = k.ca;
    const std::string e = start_error(c);
    EXPECT_TRUE(contains(e, k.flag) && contains(e, k.words))
        << "cert=" << k.cert << " key=" << k.key << " ca=" << k.ca << "\n  expected " << k.flag << " ... "
        << k.words << "\n  got: " << e;
  }
}

TEST(TlsStartTest, EncryptedKeyIsRejectedWithoutPrompting) {
  SLITHERS_REQUIRE_PKI();
  TempDir dir;
  const std::string enc = dir.file("enc.key");
  const auto r = run_process({SLITHERS_OPENSSL_BIN, "pkey", "-in", pki().server_key, "-out", enc, "-aes256",
                              "-passout", "pass:secret-passphrase"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto c = base_config();
  c.tls_cert = pki().server_cert;
  c.tls_key = enc;
  const std::string e = start_error(c);
  EXPECT_TRUE(contains(e, "--tls-key") && contains(e, "encrypted")) << e;
}

TEST(TlsStartTest, BinaryExitCodesAndMessages) {
  SLITHERS_REQUIRE_PKI();
  TempDir dir;
  // Flag combinations: exit 2 from validation, naming the flag.
  auto r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--tls-cert", pki().server_cert});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--tls-key")) << r.err;
  r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--tls-client-ca", pki().ca});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--tls-client-ca")) << r.err;
  // The same through the environment.
  r = run_process({"/usr/bin/env", "SLITHERS_TLS_KEY=" + pki().server_key, SLITHERS_SERVER_BIN, "--listen",
                   "127.0.0.1:0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--tls-key") && contains(r.err, "--tls-cert")) << r.err;
  // Unreadable files: exit 1 from start, naming the flag.
  r = run_process({SLITHERS_SERVER_BIN, "--listen", "127.0.0.1:0", "--tls-cert", dir.file("none.pem"), "--tls-key",
                   pki().server_key});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.out + r.err, "--tls-cert") && contains(r.out + r.err, "none.pem")) << r.out << r.err;
}

TEST(TlsStartTest, InsecureModeAndTlsModeAreLoggedAtStart) {
  SLITHERS_REQUIRE_PKI();
  TempDir dir;
  {
    auto s = ServerProcess::start("insecure", dir.path());
    EXPECT_TRUE(contains(s.log(), "insecure: no TLS")) << s.log();
    EXPECT_TRUE(contains(s.log(), "loopback development only")) << s.log();
    EXPECT_EQ(s.stop(SIGTERM), 0);
  }
  {
    auto s = ServerProcess::start("tls", dir.path(), {"--tls-cert", pki().server_cert, "--tls-key",
                                                      pki().server_key, "--tls-client-ca", pki().ca});
    EXPECT_FALSE(contains(s.log(), "insecure")) << s.log();
    EXPECT_EQ(s.stop(SIGTERM), 0);
  }
}

TEST(TlsClientOptionsTest, BadFilesAndCombinationsNameTheOption) {
  SLITHERS_REQUIRE_PKI();
  TempDir dir;
  client::Options o;
  o.tls_ca_file = dir.file("absent.pem");
  auto c = client::Client::connect(o);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, Code::kInvalidArgument);
  EXPECT_TRUE(contains(c.error().message, "tls_ca_file")) << c.error().message;

  o = client::Options{};
  o.tls_ca_file = pki().ca;
  o.tls_cert_file = pki().client_cert;
  c = client::Client::connect(o);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.error().message, "tls_key_file")) << c.error().message;

  o = client::Options{};
  o.tls_ca_file = pki().client_key;  // a key where a certificate is expected
  c = client::Client::connect(o);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.error().message, "tls_ca_file") && contains(c.error().message, "not PEM"))
      << c.error().message;

  o = client::Options{};
  o.tls_server_name = "localhost";  // without TLS
  c = client::Client::connect(o);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.error().message, "tls_server_name")) << c.error().message;

  o = client::Options{};
  o.token = "has a space in it!";
  c = client::Client::connect(o);
  ASSERT_FALSE(c);
  EXPECT_TRUE(contains(c.error().message, "token")) << c.error().message;
  EXPECT_FALSE(contains(c.error().message, "has a space")) << c.error().message;
}

}  // namespace
}  // namespace slithers::testing
