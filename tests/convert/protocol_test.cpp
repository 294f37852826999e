// The protocol constants shared by server and client (convert/protocol.hpp): the token rule and
// the authorization value.
#include "slithers/convert/protocol.hpp"

#include <gtest/gtest.h>

#include <string>
#include <string_view>

namespace slithers::testing {
namespace {

TEST(Protocol, TokensArePrintableAsciiWithoutSpaces) {
  EXPECT_EQ(convert::find_bad_token_char("abcDEF012-._~+/=!#$%&'()*,:;<>?@[]^`{|}"), std::string_view::npos);
  EXPECT_EQ(convert::find_bad_token_char(""), std::string_view::npos) << "the rule is on characters only";
  EXPECT_EQ(convert::find_bad_token_char("ab cd"), 2U) << "space";
  EXPECT_EQ(convert::find_bad_token_char("abc\td"), 3U) << "tab";
  EXPECT_EQ(convert::find_bad_token_char(std::string_view("a\0b", 3)), 1U) << "NUL";
  EXPECT_EQ(convert::find_bad_token_char("abc\x7f"), 3U) << "DEL";
  EXPECT_EQ(convert::find_bad_token_char("\xc3\xa9t\xc3\xa9"), 0U) << "non-ASCII";
  EXPECT_EQ(convert::find_bad_token_char("ok\nnext line"), 2U) << "the first offender";
  EXPECT_TRUE(convert::is_token_char('!'));
  EXPECT_TRUE(convert::is_token_char('~'));
  EXPECT_FALSE(convert::is_token_char(' '));
  EXPECT_FALSE(convert::is_token_char('\x7f'));
}

TEST(Protocol, AuthorizationValueIsTheBearerScheme) {
  EXPECT_EQ(convert::authorization_value("sixteen-plus-chars"), "Bearer sixteen-plus-chars");
  EXPECT_EQ(std::string(convert::kBearerScheme), "Bearer");
  EXPECT_EQ(std::string(convert::kAuthorizationMetadataKey), "authorization");
  EXPECT_EQ(std::string(convert::kReplicaMetadataKey), "x-slithers-replica");
}

}  // namespace
}  // namespace slithers::testing
