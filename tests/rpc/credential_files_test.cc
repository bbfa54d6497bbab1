// trimd's token credentials from files and directories (server/rpc/
// credential_files.h): names, and what a directory must be.
#include "server/rpc/credential_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace rotortrim::server {
namespace {

class CredentialFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-cred-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    std::filesystem::create_directory(dir_ + "/clients");
    ASSERT_EQ(chmod((dir_ + "/clients").c_str(), 0700), 0);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  void Token(const std::string& path, const std::string& text) {
    std::ofstream(path) << text << "\n";
    ASSERT_EQ(chmod(path.c_str(), 0600), 0);
  }
  std::string dir_;
};

TEST_F(CredentialFilesTest, ADirectorysTokenFilesAreCredentialsNamedAfterTheirFiles) {
  Token(dir_ + "/clients/alice.token", "alice-0123456789abcdef");
  Token(dir_ + "/clients/bob.token", "bob-0123456789abcdef");
  Token(dir_ + "/clients/notes.txt", "not a token file");
  Token(dir_ + "/ops.token", "ops-0123456789abcdef");
  CredentialFiles files;
  files.client = {dir_ + "/clients"};
  files.admin = {dir_ + "/ops.token"};
  auto c = LoadCredentials(files);
  ASSERT_TRUE(c.ok()) << c.status();
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ((*c)[0].name, "alice");
  EXPECT_EQ((*c)[0].roles, unsigned{kClientRole});
  EXPECT_EQ((*c)[1].name, "bob");
  EXPECT_EQ((*c)[2].name, "ops");
  EXPECT_EQ((*c)[2].roles, kClientRole | kAdminRole);
}

// Whoever can add a file to a token directory could add a credential: the
// directory must be this user's and writable by nobody else, and a link in
// it (to a key file of trimd's, say) is refused, as is a PEM file.
TEST_F(CredentialFilesTest, AnUnsafeDirectoryALinkOrAPemFileIsRefused) {
  Token(dir_ + "/clients/alice.token", "alice-0123456789abcdef");
  CredentialFiles files;
  files.client = {dir_ + "/clients"};
  ASSERT_EQ(chmod((dir_ + "/clients").c_str(), 0770), 0);
  auto writable = LoadCredentials(files);
  ASSERT_FALSE(writable.ok());
  EXPECT_EQ(writable.status().message(), "--client-token-file: token directory " + dir_ +
                                             "/clients: writable by group or others (chmod go-w " +
                                             dir_ + "/clients)");
  ASSERT_EQ(chmod((dir_ + "/clients").c_str(), 0700), 0);

  Token(dir_ + "/key.pem", "-----BEGIN PRIVATE KEY-----");
  std::filesystem::create_symlink(dir_ + "/key.pem", dir_ + "/clients/evil.token");
  auto link = LoadCredentials(files);
  ASSERT_FALSE(link.ok());
  EXPECT_EQ(link.status().message(), "--client-token-file: token directory " + dir_ +
                                         "/clients: evil.token is not a regular file (a link or "
                                         "another kind)");
  std::filesystem::remove(dir_ + "/clients/evil.token");

  files.admin = {dir_ + "/key.pem"};
  auto pem = LoadCredentials(files);
  ASSERT_FALSE(pem.ok());
  EXPECT_EQ(pem.status().message(), "--admin-token-file: " + dir_ +
                                        "/key.pem is a PEM file (a key or certificate), not a "
                                        "token");
}

TEST_F(CredentialFilesTest, TwoFilesOfOneNameOrOneTokenAreRefused) {
  std::filesystem::create_directory(dir_ + "/more");
  ASSERT_EQ(chmod((dir_ + "/more").c_str(), 0700), 0);
  Token(dir_ + "/clients/alice.token", "alice-0123456789abcdef");
  Token(dir_ + "/more/alice.token", "other-0123456789abcdef");
  CredentialFiles files;
  files.client = {dir_ + "/clients", dir_ + "/more"};
  auto named = LoadCredentials(files);
  ASSERT_FALSE(named.ok());
  EXPECT_NE(named.status().message().find("names the credential 'alice' as"), std::string::npos)
      << named.status();
  Token(dir_ + "/more/alice.token", "alice-0123456789abcdef");
  std::filesystem::rename(dir_ + "/more/alice.token", dir_ + "/more/carol.token");
  auto same = LoadCredentials(files);
  ASSERT_FALSE(same.ok());
  EXPECT_NE(same.status().message().find("each credential needs a token of its own"),
            std::string::npos)
      << same.status();
  std::filesystem::rename(dir_ + "/more/carol.token", dir_ + "/more/car ol.token");
  Token(dir_ + "/more/car ol.token", "carol-0123456789abcdef");
  auto odd = LoadCredentials(files);
  ASSERT_FALSE(odd.ok());
  EXPECT_NE(odd.status().message().find("the credential's name 'car ol' must be 1 to 64"),
            std::string::npos)
      << odd.status();
}

}  // namespace
}  // namespace rotortrim::server
