// CheckSecurityFiles against files that deploy/pki.sh makes in the test
// (two independent PKIs), each fault made by hand: a missing, empty,
// unreadable or wrong-kind file, a certificate of the other PKI's CA, a key
// of another identity, unsigned and tampered permissions, a governance of
// the other PKI, permissions of another identity. Each must be refused with
// a message naming the file at fault and the reason.

#include "tendril/services/security_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tendril::services {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

class SecurityFilesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    char tmpl[] = "/tmp/tendril_security_test_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    const std::string pki = std::string(TENDRIL_SOURCE_DIR) + "/deploy/pki.sh";
    for (const char* name : {"pki", "other"}) {
      const std::string cmd = pki + " " + root_ + "/" + name + " guest > " +
                              root_ + "/" + name + ".log 2>&1";
      ASSERT_EQ(std::system(cmd.c_str()), 0)
          << cmd << ": " << Read(root_ + "/" + name + ".log");
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static std::string Pki() { return root_ + "/pki"; }
  static std::string Other() { return root_ + "/other"; }
  static SecurityFiles Files(const std::string& identity) {
    return SecurityFiles::InDirectory(Pki(), identity);
  }
  // A scratch file path in the suite's folder.
  static std::string Scratch(const std::string& name) {
    return root_ + "/" + name;
  }

  // Expects CheckSecurityFiles to refuse `files`, naming `file` and a
  // reason containing `reason`.
  static void ExpectRefused(const SecurityFiles& files, const std::string& file,
                            const std::string& reason) {
    try {
      CheckSecurityFiles(files);
      ADD_FAILURE() << "accepted; expected " << file << ": " << reason;
    } catch (const SecurityFileError& e) {
      EXPECT_EQ(e.file(), file);
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(reason), std::string::npos) << what;
    }
  }

  static std::string root_;
};

std::string SecurityFilesTest::root_;

TEST_F(SecurityFilesTest, EveryIdentityOfPkiShPasses) {
  for (const char* id : {"sim", "perception", "planner", "executor", "cli",
                         "recorder", "player", "guest"}) {
    EXPECT_NO_THROW(CheckSecurityFiles(Files(id))) << id;
    EXPECT_NO_THROW(CheckSecurityFiles(SecurityFiles::InDirectory(Other(), id)))
        << id;
  }
}

TEST_F(SecurityFilesTest, PropertiesNameTheFiles) {
  const SecurityFiles f = Files("executor");
  int found = 0;
  for (const auto& [key, value] : f.ParticipantProperties()) {
    if (key == "dds.sec.auth.builtin.PKI-DH.identity_certificate") {
      EXPECT_EQ(value, "file://" + Pki() + "/executor/cert.pem");
      ++found;
    }
    if (key == "dds.sec.access.builtin.Access-Permissions.permissions") {
      EXPECT_EQ(value, "file://" + Pki() + "/executor/permissions.p7s");
      ++found;
    }
  }
  EXPECT_EQ(found, 2);
}

TEST_F(SecurityFilesTest, MissingFile) {
  SecurityFiles f = Files("sim");
  f.permissions = Pki() + "/sim/no_such.p7s";
  ExpectRefused(f, f.permissions, "is missing");
  ExpectRefused(Files("nobody"), Pki() + "/nobody/cert.pem", "is missing");
}

TEST_F(SecurityFilesTest, NotARegularFileOrEmpty) {
  SecurityFiles f = Files("sim");
  f.private_key = Pki() + "/sim";
  ExpectRefused(f, f.private_key, "not a regular file");
  f = Files("sim");
  f.governance = Scratch("empty.p7s");
  Write(f.governance, "");
  ExpectRefused(f, f.governance, "is empty");
}

TEST_F(SecurityFilesTest, UnreadableFile) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads a file of mode 000";
  SecurityFiles f = Files("sim");
  f.private_key = Scratch("unreadable.pem");
  Write(f.private_key, Read(Files("sim").private_key));
  chmod(f.private_key.c_str(), 0);
  ExpectRefused(f, f.private_key, "cannot be read");
}

TEST_F(SecurityFilesTest, WrongKindOfFile) {
  SecurityFiles f = Files("sim");
  f.certificate = f.private_key;
  ExpectRefused(f, f.certificate, "not a PEM X.509 certificate");
  f = Files("sim");
  f.identity_ca = f.certificate;  // a leaf certificate, not a CA
  ExpectRefused(f, f.identity_ca, "not a CA certificate");
  f = Files("sim");
  f.private_key = f.certificate;
  ExpectRefused(f, f.private_key, "not an unencrypted PEM key");
}

TEST_F(SecurityFilesTest, CertificateOfAnotherCa) {
  SecurityFiles f = Files("executor");
  f.certificate = Other() + "/executor/cert.pem";
  f.private_key = Other() + "/executor/key.pem";
  ExpectRefused(f, f.certificate, "does not verify against the identity CA");
}

TEST_F(SecurityFilesTest, KeyOfAnotherIdentity) {
  SecurityFiles f = Files("executor");
  f.private_key = Files("planner").private_key;
  ExpectRefused(f, f.private_key, "does not belong to the certificate");
}

TEST_F(SecurityFilesTest, UnsignedPermissions) {
  SecurityFiles f = Files("sim");
  f.permissions = Pki() + "/ca/sim.permissions.xml";
  ExpectRefused(f, f.permissions, "not an S/MIME signed document");
}

TEST_F(SecurityFilesTest, PermissionsTamperedAfterSigning) {
  // Give the simulator the right to publish arm commands: same length, so
  // only the signature can tell.
  std::string text = Read(Files("sim").permissions);
  const std::string from = "<topic>rt/tendril/arm/state</topic>";
  const std::string to = "<topic>rt/tendril/arm/cmmnd</topic>";
  const size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  SecurityFiles f = Files("sim");
  f.permissions = Scratch("tampered.p7s");
  Write(f.permissions, text);
  ExpectRefused(f, f.permissions, "does not verify against the permissions CA");
  // The untouched copy passes: the refusal is the change.
  Write(f.permissions, Read(Files("sim").permissions));
  EXPECT_NO_THROW(CheckSecurityFiles(f));
}

TEST_F(SecurityFilesTest, GovernanceOfAnotherPermissionsCa) {
  SecurityFiles f = Files("planner");
  f.governance = Other() + "/governance.p7s";
  ExpectRefused(f, f.governance, "does not verify against the permissions CA");
}

TEST_F(SecurityFilesTest, PermissionsOfAnotherIdentity) {
  SecurityFiles f = Files("sim");
  f.permissions = Files("executor").permissions;
  ExpectRefused(f, f.permissions, "the permissions grant 'CN=tendril-executor");
}

TEST_F(SecurityFilesTest, PkiShRefusesToOverwrite) {
  const std::string cmd = std::string(TENDRIL_SOURCE_DIR) + "/deploy/pki.sh " +
                          Pki() + " > /dev/null 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_NO_THROW(CheckSecurityFiles(Files("sim")));
}

}  // namespace
}  // namespace tendril::services
