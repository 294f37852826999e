// Token-file parsing, constant-time comparison, the authorisation decision and the security
// flags' static checks, without a server.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "slithers/server/config.hpp"
#include "slithers/server/security.hpp"

namespace slithers::server {
namespace {

constexpr const char* kWrite = "write-token-0123456789";
constexpr const char* kRead = "read-token-abcdefghij";

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(TokenFileTest, CommentsBlankLinesRolesAndCrlf) {
  const std::string text = std::string("# tokens of the test\n\n  ") + kWrite + "\r\n" + kRead + " read\n" +
                           "another-write-token-xyz write   \n\t# indented comment\n";
  auto t = parse_token_file(text, "tokens");
  ASSERT_TRUE(t) << t.error().message;
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ((*t)[0].token, kWrite);
  EXPECT_EQ((*t)[0].role, Role::kWrite);
  EXPECT_EQ((*t)[1].token, kRead);
  EXPECT_EQ((*t)[1].role, Role::kRead);
  EXPECT_EQ((*t)[2].token, "another-write-token-xyz");
  EXPECT_EQ((*t)[2].role, Role::kWrite);
}

TEST(TokenFileTest, EmptyFileParsesToNoTokens) {
  auto t = parse_token_file("# nothing yet\n\n", "tokens");
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->empty());
}

TEST(TokenFileTest, ShortTokenRejectedWithLineAndWithoutTheToken) {
  auto t = parse_token_file("# c\nshort-secret\n", "tokens");
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().code, Code::kInvalidArgument);
  EXPECT_TRUE(has(t.error().message, "tokens:2")) << t.error().message;
  EXPECT_TRUE(has(t.error().message, "at least 16")) << t.error().message;
  EXPECT_FALSE(has(t.error().message, "short-secret")) << t.error().message;
}

TEST(TokenFileTest, UnknownRoleExtraFieldsDuplicatesAndControlCharactersRejected) {
  const std::string tok = kWrite;
  for (const auto& [text, expect] : std::vector<std::pair<std::string, std::string>>{
           {tok + " admin\n", "role must be 'read' or 'write'"},
           {tok + " read extra\n", "got 3 fields"},
           {tok + "\n" + tok + " read\n", "same token as on line 1"},
           {std::string("token-with-\x01-control-char\n"), "not printable ASCII"},
           {std::string("token-with-\xc3\xa9-non-ascii-char\n"), "not printable ASCII"}}) {
    auto t = parse_token_file(text, "f");
    ASSERT_FALSE(t) << text;
    EXPECT_TRUE(has(t.error().message, expect)) << t.error().message;
    EXPECT_FALSE(has(t.error().message, tok)) << t.error().message;
  }
}

TEST(ConstantTimeEqualTest, EqualityOnly) {
  EXPECT_TRUE(constant_time_equal("", ""));
  EXPECT_TRUE(constant_time_equal(kWrite, kWrite));
  EXPECT_FALSE(constant_time_equal(kWrite, kRead));
  EXPECT_FALSE(constant_time_equal("abc", "abcd"));  // prefix
  EXPECT_FALSE(constant_time_equal("abcd", "abc"));
  EXPECT_FALSE(constant_time_equal("abc", std::string_view("abc\0", 4)));  // NUL padding is not equal
  EXPECT_FALSE(constant_time_equal("abcdefghijklmnop", "abcdefghijklmnoq"));  // last byte
  EXPECT_FALSE(constant_time_equal("", "a"));
}

Authorizer make(AuthScope scope) { return Authorizer({{kWrite, Role::kWrite}, {kRead, Role::kRead}}, scope); }

Code check(const Authorizer& a, std::vector<std::string_view> headers, std::string_view method) {
  const Status s = a.check(headers, method, "ipv4:127.0.0.1:1");
  return s.ok() ? Code::kOk : s.error().code;
}

TEST(AuthorizerTest, WritesScopeDecisions) {
  const Authorizer a = make(AuthScope::kWrites);
  const std::string w = std::string("Bearer ") + kWrite, r = std::string("Bearer ") + kRead;
  for (const char* m : {"PutRobot", "DeleteRobot"}) {
    EXPECT_EQ(check(a, {}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {"Basic dXNlcjpwdw=="}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {"Bearer"}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {"Bearer    "}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {kWrite}, m), Code::kUnauthenticated) << m;  // no scheme
    EXPECT_EQ(check(a, {"Bearer not-a-known-token-at-all"}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {w, w}, m), Code::kUnauthenticated) << m;  // two headers
    EXPECT_EQ(check(a, {r}, m), Code::kPermissionDenied) << m;
    EXPECT_EQ(check(a, {w}, m), Code::kOk) << m;
    EXPECT_EQ(check(a, {std::string("bearer ") + kWrite}, m), Code::kOk) << m;  // scheme is case-insensitive
  }
  for (const char* m : {"ListRobots", "GetRobot", "Plan", "Track"}) {
    EXPECT_EQ(check(a, {}, m), Code::kOk) << m;
    EXPECT_EQ(check(a, {"garbage"}, m), Code::kOk) << m;  // open: the header is not looked at
  }
}

TEST(AuthorizerTest, AllScopeDecisions) {
  const Authorizer a = make(AuthScope::kAll);
  const std::string w = std::string("Bearer ") + kWrite, r = std::string("Bearer ") + kRead;
  for (const char* m : {"ListRobots", "GetRobot", "Plan", "Track"}) {
    EXPECT_EQ(check(a, {}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {"Bearer unknown-token-000000000"}, m), Code::kUnauthenticated) << m;
    EXPECT_EQ(check(a, {r}, m), Code::kOk) << m;
    EXPECT_EQ(check(a, {w}, m), Code::kOk) << m;
  }
  EXPECT_EQ(check(a, {r}, "PutRobot"), Code::kPermissionDenied);
}

TEST(AuthorizerTest, MessagesSayWhatIsWrongAndNeverEchoTheToken) {
  const Authorizer a = make(AuthScope::kWrites);
  const std::string unknown = "Bearer this-is-a-secret-wrong-token";
  const Status s = a.check({unknown}, "PutRobot", "peer");
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "invalid token")) << s.error().message;
  EXPECT_TRUE(has(s.error().message, "PutRobot")) << s.error().message;
  EXPECT_FALSE(has(s.error().message, "this-is-a-secret")) << s.error().message;
  const Status missing = a.check({}, "DeleteRobot", "peer");
  EXPECT_TRUE(has(missing.error().message, "authorization: Bearer <token>")) << missing.error().message;
  const Status ro = a.check({std::string("Bearer ") + kRead}, "PutRobot", "peer");
  EXPECT_TRUE(has(ro.error().message, "read token")) << ro.error().message;
  EXPECT_FALSE(has(ro.error().message, kRead)) << ro.error().message;
}

TEST(AuthorizerTest, NoTokensMeansOpen) {
  const Authorizer a;
  EXPECT_FALSE(a.enabled());
  EXPECT_EQ(check(a, {}, "PutRobot"), Code::kOk);
  EXPECT_EQ(check(a, {"garbage"}, "DeleteRobot"), Code::kOk);
}

ServerConfig config() {
  ServerConfig c;
  c.listen = "127.0.0.1:0";
  return c;
}

TEST(SecurityFlagsTest, CombinationsNameTheFlag) {
  auto c = config();
  c.tls_cert = "cert.pem";
  auto s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "--tls-key")) << s.error().message;

  c = config();
  c.tls_key = "key.pem";
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "--tls-cert")) << s.error().message;

  c = config();
  c.tls_client_ca = "ca.pem";
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "--tls-client-ca")) << s.error().message;

  c = config();
  c.auth_scope = "everything";
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "--auth-scope")) << s.error().message;

  c = config();
  c.auth_scope = "all";  // without any token
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "--auth-scope")) << s.error().message;

  c = config();
  c.auth_token = "too-short";
  s = validate(c);
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(has(s.error().message, "SLITHERS_AUTH_TOKEN")) << s.error().message;
  EXPECT_FALSE(has(s.error().message, "too-short")) << s.error().message;

  c = config();
  c.auth_token = kWrite;
  c.auth_scope = "all";
  EXPECT_TRUE(validate(c).ok());
}

TEST(SecurityFlagsTest, ParsedFromFlagsAndEnvironment) {
  const char* argv[] = {"slithers-server", "--tls-cert", "c.pem", "--tls-key", "k.pem", "--tls-client-ca", "ca.pem",
                        "--auth-token-file", "tok", "--auth-scope", "all"};
  const auto p = parse_config(11, argv);
  ASSERT_FALSE(p.exit) << p.message;
  EXPECT_EQ(p.config.tls_cert, "c.pem");
  EXPECT_EQ(p.config.tls_key, "k.pem");
  EXPECT_EQ(p.config.tls_client_ca, "ca.pem");
  EXPECT_EQ(p.config.auth_token_file, "tok");
  EXPECT_EQ(p.config.auth_scope, "all");

  // No flag carries a token value.
  const char* with_token[] = {"slithers-server", "--auth-token", kWrite};
  const auto bad = parse_config(3, with_token);
  EXPECT_TRUE(bad.exit);
  EXPECT_NE(bad.exit_code, 0) << bad.message;

  const char* scope[] = {"slithers-server", "--auth-scope", "some"};
  const auto bad_scope = parse_config(3, scope);
  EXPECT_TRUE(bad_scope.exit);
  EXPECT_NE(bad_scope.exit_code, 0);
  EXPECT_TRUE(has(bad_scope.message, "--auth-scope")) << bad_scope.message;
}

}  // namespace
}  // namespace slithers::server
