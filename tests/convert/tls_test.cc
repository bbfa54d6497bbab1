// ClientCredentials and ServerCredentials (proto/tls.h): what they refuse.
// The TLS handshake itself is exercised by the service test with a real
// certificate (ServiceTest.ATlsTrimdServesClientsAndWorkersThatTrustItsCertificate).
#include "proto/tls.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

namespace rotortrim {
namespace {

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/rotortrim-tls-XXXXXX";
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

TEST_F(TlsTest, WithoutFilesChannelsArePlainText) {
  EXPECT_TRUE(ClientCredentials("").ok());
  EXPECT_TRUE(ServerCredentials("", "").ok());
}

TEST_F(TlsTest, RefusesHalfASettingAnOpenKeyAndFilesThatAreNotPem) {
  const std::string pem = "-----BEGIN CERTIFICATE-----\nMIIB\n-----END CERTIFICATE-----\n";
  const std::string cert = Write("cert.pem", pem, 0644);
  const std::string key = Write("key.pem", pem, 0600);
  EXPECT_EQ(ServerCredentials(cert, "").status().message(),
            "--tls-cert and --tls-key: give both or neither");
  EXPECT_EQ(ServerCredentials("", key).status().message(),
            "--tls-cert and --tls-key: give both or neither");
  const std::string open_key = Write("open.pem", pem, 0640);
  EXPECT_EQ(ServerCredentials(cert, open_key).status().message(),
            "TLS key file " + open_key +
                ": mode 0640 lets group or others read or change it (chmod 600 " + open_key + ")");
  const std::string text = Write("text.pem", "not a certificate\n", 0600);
  EXPECT_EQ(ServerCredentials(text, key).status().message(),
            "TLS certificate file " + text + ": not a PEM file");
  EXPECT_EQ(ClientCredentials(text).status().message(), "TLS CA file " + text + ": not a PEM file");
  EXPECT_EQ(ClientCredentials(dir_ + "/missing").status().message(),
            "TLS CA file " + dir_ + "/missing: cannot read");
}

}  // namespace
}  // namespace rotortrim
