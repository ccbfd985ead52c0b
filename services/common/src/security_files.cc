#include "tendril/services/security_files.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

namespace tendril::services {
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using X509Ptr = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using BioPtr = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using StorePtr =
    std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtxPtr =
    std::unique_ptr<X509_STORE_CTX,
                    Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;

// The last OpenSSL error as text (and the queue emptied), or `fallback`.
std::string OpenSslError(const std::string& fallback) {
  const unsigned long code = ERR_peek_last_error();
  ERR_clear_error();
  if (code == 0) return fallback;
  char buf[256];
  ERR_error_string_n(code, buf, sizeof buf);
  return fallback + " (" + buf + ")";
}

// The whole file; throws when it is missing, not a regular file, unreadable
// or empty.
std::string ReadFile(const std::string& path, const char* what) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    throw SecurityFileError(
        path, std::string(what) + " is missing (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    throw SecurityFileError(path, std::string(what) + " is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) {
    throw SecurityFileError(path, std::string(what) + " cannot be read (" +
                                      std::strerror(errno) + ")");
  }
  if (text.str().empty()) {
    throw SecurityFileError(path, std::string(what) + " is empty");
  }
  return text.str();
}

BioPtr MemoryBio(const std::string& text) {
  return BioPtr(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

X509Ptr ReadCertificate(const std::string& path, const char* what) {
  const std::string text = ReadFile(path, what);
  BioPtr bio = MemoryBio(text);
  X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    throw SecurityFileError(
        path,
        OpenSslError(std::string(what) + " is not a PEM X.509 certificate"));
  }
  return cert;
}

std::string Subject(X509* cert) {
  char buf[512];
  X509_NAME_oneline(X509_get_subject_name(cert), buf, sizeof buf);
  return buf;
}

// The certificate's validity covers now; throws otherwise.
void CheckValidNow(X509* cert, const std::string& path, const char* what) {
  if (X509_cmp_current_time(X509_get0_notBefore(cert)) > 0) {
    throw SecurityFileError(path, std::string(what) + " is not valid yet");
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert)) < 0) {
    throw SecurityFileError(path, std::string(what) + " has expired");
  }
}

X509Ptr ReadCa(const std::string& path, const char* what) {
  X509Ptr ca = ReadCertificate(path, what);
  if (X509_check_ca(ca.get()) == 0) {
    throw SecurityFileError(path, std::string(what) + " (" + Subject(ca.get()) +
                                      ") is not a CA certificate");
  }
  if (X509_check_issued(ca.get(), ca.get()) != X509_V_OK) {
    throw SecurityFileError(path, std::string(what) + " (" + Subject(ca.get()) +
                                      ") is not self-signed");
  }
  CheckValidNow(ca.get(), path, what);
  return ca;
}

StorePtr StoreOf(X509* ca) {
  StorePtr store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca) != 1) {
    throw std::runtime_error(OpenSslError("cannot make an X509 store"));
  }
  return store;
}

// Checks that `cert` chains to `ca` now; throws naming cert_path.
void CheckIssuedBy(X509* cert, X509* ca, const std::string& cert_path,
                   const std::string& ca_path) {
  StorePtr store = StoreOf(ca);
  StoreCtxPtr ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr) != 1) {
    throw std::runtime_error(OpenSslError("cannot make an X509 store context"));
  }
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    ERR_clear_error();
    throw SecurityFileError(
        cert_path, "the certificate (" + Subject(cert) +
                       ") does not verify against the identity CA " + ca_path +
                       ": " + X509_verify_cert_error_string(err));
  }
}

// Verifies an S/MIME file signed by `ca` and returns the signed text.
std::string VerifySigned(const std::string& path, X509* ca,
                         const std::string& ca_path, const char* what) {
  const std::string text = ReadFile(path, what);
  BioPtr in = MemoryBio(text);
  BIO* content_raw = nullptr;
  Pkcs7Ptr p7(SMIME_read_PKCS7(in.get(), &content_raw));
  BioPtr content(content_raw);
  if (!p7) {
    throw SecurityFileError(
        path, OpenSslError(std::string(what) +
                           " is not an S/MIME signed document (sign it with "
                           "openssl smime -sign -text)"));
  }
  if (!PKCS7_type_is_signed(p7.get())) {
    throw SecurityFileError(path, std::string(what) + " is not signed");
  }
  StorePtr store = StoreOf(ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(),
                   PKCS7_TEXT) != 1) {
    throw SecurityFileError(
        path,
        OpenSslError(std::string(what) +
                     " does not verify against the permissions CA " + ca_path +
                     ": changed after signing, or signed by another "
                     "key"));
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<size_t>(n));
}

// The text of the first <tag>…</tag> element, trimmed; empty when none.
std::string ElementText(const std::string& xml, const std::string& tag) {
  const size_t open = xml.find("<" + tag + ">");
  if (open == std::string::npos) return "";
  const size_t begin = open + tag.size() + 2;
  const size_t end = xml.find("</" + tag + ">", begin);
  if (end == std::string::npos) return "";
  std::string v = xml.substr(begin, end - begin);
  const size_t a = v.find_first_not_of(" \t\r\n");
  const size_t b = v.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? "" : v.substr(a, b - a + 1);
}

// The value of the attribute `key` (e.g. "CN") of a distinguished name
// written "CN=x,O=y" or "/O=y/CN=x"; empty when absent.
std::string NameAttribute(const std::string& name, const std::string& key) {
  size_t pos = 0;
  while (pos < name.size()) {
    while (pos < name.size() &&
           (name[pos] == ',' || name[pos] == '/' || name[pos] == ' ')) {
      ++pos;
    }
    size_t end = name.find_first_of(",/", pos);
    if (end == std::string::npos) end = name.size();
    const std::string part = name.substr(pos, end - pos);
    const size_t eq = part.find('=');
    if (eq != std::string::npos) {
      std::string k = part.substr(0, eq);
      while (!k.empty() && k.back() == ' ') k.pop_back();
      if (k == key) {
        std::string v = part.substr(eq + 1);
        while (!v.empty() && v.front() == ' ') v.erase(v.begin());
        return v;
      }
    }
    pos = end;
  }
  return "";
}

}  // namespace

SecurityFiles SecurityFiles::InDirectory(const std::string& dir,
                                         const std::string& identity) {
  SecurityFiles f;
  f.identity_ca = dir + "/identity_ca.pem";
  f.permissions_ca = dir + "/permissions_ca.pem";
  f.governance = dir + "/governance.p7s";
  f.certificate = dir + "/" + identity + "/cert.pem";
  f.private_key = dir + "/" + identity + "/key.pem";
  f.permissions = dir + "/" + identity + "/permissions.p7s";
  return f;
}

std::vector<std::pair<std::string, std::string>>
SecurityFiles::ParticipantProperties() const {
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", "file://" + identity_ca},
      {auth + "identity_certificate", "file://" + certificate},
      {auth + "private_key", "file://" + private_key},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", "file://" + permissions_ca},
      {access + "governance", "file://" + governance},
      {access + "permissions", "file://" + permissions},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

void CheckSecurityFiles(const SecurityFiles& files) {
  ERR_clear_error();
  X509Ptr identity_ca = ReadCa(files.identity_ca, "the identity CA");
  X509Ptr permissions_ca = ReadCa(files.permissions_ca, "the permissions CA");

  X509Ptr cert = ReadCertificate(files.certificate, "the identity certificate");
  CheckIssuedBy(cert.get(), identity_ca.get(), files.certificate,
                files.identity_ca);

  const std::string key_text = ReadFile(files.private_key, "the private key");
  BioPtr key_bio = MemoryBio(key_text);
  KeyPtr key(PEM_read_bio_PrivateKey(key_bio.get(), nullptr, nullptr, nullptr));
  if (!key) {
    throw SecurityFileError(
        files.private_key,
        OpenSslError("the private key is not an unencrypted PEM key"));
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw SecurityFileError(files.private_key,
                            "the private key does not belong to the "
                            "certificate " +
                                files.certificate + " (" + Subject(cert.get()) +
                                ")");
  }

  const std::string governance =
      VerifySigned(files.governance, permissions_ca.get(), files.permissions_ca,
                   "the governance document");
  if (governance.find("<domain_access_rules>") == std::string::npos) {
    throw SecurityFileError(files.governance,
                            "the governance document has no "
                            "<domain_access_rules>");
  }

  const std::string permissions =
      VerifySigned(files.permissions, permissions_ca.get(),
                   files.permissions_ca, "the permissions document");
  const std::string subject = ElementText(permissions, "subject_name");
  if (subject.empty()) {
    throw SecurityFileError(files.permissions,
                            "the permissions document has no <subject_name>");
  }
  const std::string cert_subject = Subject(cert.get());
  const std::string cn = NameAttribute(cert_subject, "CN");
  if (cn.empty() || NameAttribute(subject, "CN") != cn) {
    throw SecurityFileError(files.permissions,
                            "the permissions grant '" + subject +
                                "', not the certificate's subject " +
                                cert_subject + " (" + files.certificate + ")");
  }
}

}  // namespace tendril::services
