// Tokens and origins: a viewer watches, an operator may ask, anyone else and other sites' pages
// are turned away.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "dashboard/gateway/access.h"

namespace maglev::dashboard {
namespace {

TEST(AccessTokens, GeneratedTokensAreLongRandomAndGrantTheirRoleOnly) {
  const AccessTokens t = AccessTokens::generate();
  EXPECT_EQ(t.viewer().size(), 32u);
  EXPECT_NE(t.viewer(), t.operator_token());
  EXPECT_EQ(t.role_of(t.viewer()), Role::kViewer);
  EXPECT_EQ(t.role_of(t.operator_token()), Role::kOperator);
  EXPECT_EQ(t.role_of(""), std::nullopt);
  std::string almost = t.operator_token();
  almost.back() = almost.back() == '0' ? '1' : '0';
  EXPECT_EQ(t.role_of(almost), std::nullopt);
  EXPECT_EQ(t.role_of(t.operator_token() + "x"), std::nullopt);
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) seen.insert(random_token());
  EXPECT_EQ(seen.size(), 100u);
}

class TokenFile : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    std::ofstream(path_) << text;
    return path_;
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::string path_ = std::string(MAGLEV_TEST_TMP) + "/tokens-" + std::to_string(::getpid());
};

TEST_F(TokenFile, ALabsFixedTokensAreRead) {
  const auto t = AccessTokens::from_file(
      write("# lab tokens\nviewer 0123456789abcdef0123\noperator fedcba9876543210fedc\n"));
  EXPECT_EQ(t.role_of("0123456789abcdef0123"), Role::kViewer);
  EXPECT_EQ(t.role_of("fedcba9876543210fedc"), Role::kOperator);
}

TEST_F(TokenFile, BadFilesNameTheLineAndWhatIsWrong) {
  const auto message = [&](const std::string& text) {
    try {
      AccessTokens::from_file(write(text));
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("viewer short\n").find(":1: a token of at least 16"), std::string::npos);
  EXPECT_NE(message("admin 0123456789abcdef0123\n").find(":1: unknown role 'admin'"),
            std::string::npos);
  EXPECT_NE(message("viewer 0123456789abcdef0123\nviewer 0123456789abcdef0124\n")
                .find(":2: the viewer token is given twice"),
            std::string::npos);
  EXPECT_NE(message("viewer 0123456789abcdef0123\n").find("needs a viewer and an operator"),
            std::string::npos);
  EXPECT_NE(
      message("viewer 0123456789abcdef0123\noperator 0123456789abcdef0123\n").find("share a token"),
      std::string::npos);
  EXPECT_THROW(AccessTokens::from_file("/nonexistent/tokens"), std::runtime_error);
}

TEST(Origin, OnlyTheGatewaysOwnPagesOrNoBrowserAtAll) {
  const auto own = own_origins("127.0.0.1", 8080, false);
  EXPECT_TRUE(origin_allowed(std::nullopt, own));  // curl, a script
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8080", own));
  EXPECT_TRUE(origin_allowed("http://localhost:8080", own));
  EXPECT_FALSE(origin_allowed("http://localhost:8081", own));
  EXPECT_FALSE(origin_allowed("https://127.0.0.1:8080", own));
  EXPECT_FALSE(origin_allowed("http://evil.example", own));
  EXPECT_FALSE(origin_allowed("null", own));  // a sandboxed or file:// page
  EXPECT_EQ(own_origins("10.0.0.5", 443, true), std::vector<std::string>{"https://10.0.0.5:443"});
  EXPECT_EQ(own_origins("::1", 8080, false).front(), "http://[::1]:8080");
}

}  // namespace
}  // namespace maglev::dashboard
