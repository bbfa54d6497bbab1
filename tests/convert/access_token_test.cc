// ReadTokenFile and TokensEqual (proto/access_token.h).
#include "proto/access_token.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace rotortrim {
namespace {

class AccessTokenTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-token-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text, mode_t mode) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    EXPECT_EQ(chmod(path.c_str(), mode), 0);
    return path;
  }
  std::string dir_;
};

TEST_F(AccessTokenTest, ReadsTheFirstLineWithoutSurroundingSpace) {
  const std::string path = Write("t", "  0123456789abcdefXYZ \nsecond line\n", 0600);
  absl::StatusOr<std::string> t = ReadTokenFile(path);
  ASSERT_TRUE(t.ok()) << t.status();
  EXPECT_EQ(*t, "0123456789abcdefXYZ");
  EXPECT_TRUE(ReadTokenFile(Write("r", "0123456789abcdef", 0400)).ok());
}

TEST_F(AccessTokenTest, RefusesFilesOthersCanReadAndEmptyOrShortTokens) {
  const std::string open = Write("open", "0123456789abcdef\n", 0644);
  EXPECT_EQ(ReadTokenFile(open).status().message(),
            "token file " + open +
                ": mode 0644 lets group or others read or change it (chmod 600 " + open + ")");
  EXPECT_FALSE(ReadTokenFile(Write("group", "0123456789abcdef\n", 0620)).ok());
  const std::string empty = Write("empty", "\n", 0600);
  EXPECT_EQ(ReadTokenFile(empty).status().message(), "token file " + empty + ": empty");
  const std::string short_one = Write("short", "abc\n", 0600);
  EXPECT_EQ(ReadTokenFile(short_one).status().message(),
            "token file " + short_one +
                ": 3 characters, at least 16 needed (head -c 32 /dev/urandom | base64)");
  EXPECT_EQ(ReadTokenFile(dir_ + "/missing").status().message(),
            "token file " + dir_ + "/missing: no such file");
}

TEST(TokensEqualTest, EqualOnlyWhenEveryCharacterAndTheLengthAgree) {
  EXPECT_TRUE(TokensEqual("Bearer abc", "Bearer abc"));
  EXPECT_FALSE(TokensEqual("Bearer abc", "Bearer abd"));
  EXPECT_FALSE(TokensEqual("Bearer abc", "Bearer ab"));
  EXPECT_FALSE(TokensEqual("Bearer ab", "Bearer abc"));
  EXPECT_FALSE(TokensEqual("", "x"));
  EXPECT_TRUE(TokensEqual("", ""));
}

}  // namespace
}  // namespace rotortrim
