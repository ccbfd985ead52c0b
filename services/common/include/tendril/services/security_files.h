#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace tendril::services {

/// A DDS Security file that cannot be used: what() names the file and says
/// why (missing, unreadable, not a certificate, unsigned, tampered, issued
/// by another CA, …).
class SecurityFileError : public std::runtime_error {
 public:
  SecurityFileError(std::string file, const std::string& reason)
      : std::runtime_error(file + ": " + reason), file_(std::move(file)) {}
  /// The file at fault.
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

/// The DDS Security files of one identity, as deploy/pki.sh lays them out:
/// DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s and
/// DIR/IDENTITY/{cert.pem,key.pem,permissions.p7s}.
struct SecurityFiles {
  std::string identity_ca;
  std::string permissions_ca;
  std::string governance;
  std::string certificate;
  std::string private_key;
  std::string permissions;

  /// The files of `identity` under `dir`.
  static SecurityFiles InDirectory(const std::string& dir,
                                   const std::string& identity);
  /// The Fast DDS 2.9 participant properties that use these files (PKI-DH
  /// authentication, Access-Permissions, AES-GCM-GMAC), as name/value.
  std::vector<std::pair<std::string, std::string>> ParticipantProperties()
      const;
};

/// Checks with OpenSSL, before Fast DDS sees them (it reports only
/// "initialization error"), that the files can serve: each exists, is a
/// regular readable file and parses (PEM certificate, PEM key, S/MIME);
/// both CAs are self-signed CA certificates in their validity period; the
/// certificate is issued by the identity CA, valid now, and matches the
/// private key; the governance and the permissions are signed by the
/// permissions CA and unchanged since; the permissions grant the
/// certificate's subject. Throws SecurityFileError for the first fault.
void CheckSecurityFiles(const SecurityFiles& files);

}  // namespace tendril::services
