#include "tendril/services/node.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/PublisherListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/SubscriberListener.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "tendril/services/arg_parser.h"
#include "tendril/services/log.h"
#include "tendril/services/network_interfaces.h"
#include "tendril/services/security_files.h"
#include "tendril/services/shm_participant_id.h"

namespace tendril::services {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? v : "";
}

// With TENDRIL_LOG_MATCHES set, logs every change in the number of peers a
// writer or reader of a Node is matched with, stamped with the wall clock
// (seconds since the epoch, as message stamps): how startup time is
// measured from outside (tests/multiprocess/startup_test.sh).
class MatchLog : public dds::PublisherListener, public dds::SubscriberListener {
 public:
  void on_publication_matched(
      dds::DataWriter* writer,
      const dds::PublicationMatchedStatus& status) override {
    Logf("match at %.6f: writer %s now has %d reader(s)", WallSeconds(),
         writer->get_topic()->get_name().c_str(), status.current_count);
  }
  void on_subscription_matched(
      dds::DataReader* reader,
      const dds::SubscriptionMatchedStatus& status) override {
    Logf("match at %.6f: reader %s now has %d writer(s)", WallSeconds(),
         reader->get_topicdescription()->get_name().c_str(),
         status.current_count);
  }

  // Logs that the node's participant exists, with the same clock.
  void LogCreated() { Logf("participant created at %.6f", WallSeconds()); }

 private:
  static double WallSeconds() {
    return std::chrono::duration<double>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
};

// The match log when TENDRIL_LOG_MATCHES is set (not to 0), else nullptr.
MatchLog* MatchLogIfAsked() {
  static MatchLog log;
  const char* v = std::getenv("TENDRIL_LOG_MATCHES");
  return v != nullptr && *v != '\0' && std::string(v) != "0" ? &log : nullptr;
}

// Loads every file of a ':'-separated list; throws naming the one that fails.
void LoadExtraProfiles(const std::string& node, const std::string& list,
                       dds::DomainParticipantFactory* factory) {
  size_t begin = 0;
  while (begin <= list.size()) {
    size_t end = list.find(':', begin);
    if (end == std::string::npos) end = list.size();
    const std::string path = list.substr(begin, end - begin);
    begin = end + 1;
    if (path.empty()) continue;
    if (!Exists(path) ||
        factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(node +
                               ": cannot load the participant profiles " +
                               path + " (TENDRIL_PARTICIPANT_PROFILES)");
    }
  }
}

// Waits for the interfaces the participant's UDPv4 whitelists name to be
// running (TENDRIL_NETWORK_WAIT seconds, default 30); throws naming the
// addresses still missing then. Without this, Fast DDS 2.9 binds such a
// transport to no address at all and the service waits forever, matched
// with nobody.
void WaitForWhitelistedInterfaces(const std::string& name,
                                  const std::string& profile,
                                  const dds::DomainParticipantQos& qos) {
  std::vector<std::string> whitelist;
  for (const auto& transport : qos.transport().user_transports) {
    const auto udp = std::dynamic_pointer_cast<
        eprosima::fastdds::rtps::UDPv4TransportDescriptor>(transport);
    if (udp == nullptr) continue;
    whitelist.insert(whitelist.end(), udp->interfaceWhiteList.begin(),
                     udp->interfaceWhiteList.end());
  }
  if (whitelist.empty()) return;
  double wait_s = 30;
  if (const char* env = std::getenv("TENDRIL_NETWORK_WAIT")) {
    const std::optional<double> s = ParseNumber(env);
    if (!s || *s < 0 || *s > 86400) {
      throw std::runtime_error(name + ": TENDRIL_NETWORK_WAIT='" + env +
                               "' is not a number of seconds from 0 to 86400");
    }
    wait_s = *s;
  }
  const std::vector<std::string> missing = WaitForRunningInterfaces(
      whitelist, std::chrono::milliseconds(static_cast<long>(wait_s * 1000)));
  if (missing.empty()) return;
  std::string names;
  for (const std::string& a : missing) names += (names.empty() ? "" : ", ") + a;
  throw std::runtime_error(
      name + ": no running network interface has the address " + names +
      " that the UDPv4 interfaceWhiteList of profile " + profile +
      " names (waited " + std::to_string(static_cast<long>(wait_s)) +
      " s, TENDRIL_NETWORK_WAIT): with it the participant could reach "
      "nobody");
}

// A participant of `options.participant_profile` on `domain` (−1: the
// profile's), with an unused shared-memory participant id and, with a
// security directory, the DDS Security properties of its identity once the
// files passed the checks.
dds::DomainParticipant* CreateFromProfile(
    const std::string& name, const NodeOptions& options, int domain,
    dds::DomainParticipantFactory* factory, const dds::StatusMask& mask) {
  // Fast DDS reads FASTRTPS_DEFAULT_PROFILES_FILE only when something asks
  // for it; looking a profile up does not.
  factory->load_profiles();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(
          options.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error(name + ": no participant profile named " +
                             options.participant_profile);
  }
  if (domain < 0) {
    // The profile's domain: creating from a QoS needs it explicitly.
    eprosima::fastrtps::ParticipantAttributes attributes;
    domain = eprosima::fastrtps::xmlparser::XMLProfileManager::
                         fillParticipantAttributes(options.participant_profile,
                                                   attributes, false) ==
                     eprosima::fastrtps::xmlparser::XMLP_ret::XML_OK
                 ? static_cast<int>(attributes.domainId)
                 : 0;
  }
  // A participant id no shared-memory port file uses yet, so a service
  // restarted after a crash does not inherit its dead predecessor's port
  // (see shm_participant_id.h). Within the first 32, the ids the unicast
  // profiles' initial peers cover.
  if (qos.wire_protocol().participant_id < 0) {
    qos.wire_protocol().participant_id =
        UnusedShmParticipantId(domain, "/dev/shm", 32);
  }
  std::string identity;
  if (!options.security_dir.empty()) {
    identity = SecurityIdentity(name, options);
    const SecurityFiles files =
        SecurityFiles::InDirectory(options.security_dir, identity);
    try {
      CheckSecurityFiles(files);
    } catch (const SecurityFileError& e) {
      throw std::runtime_error(name + ": DDS Security: " + e.what());
    }
    for (const auto& [key, value] : files.ParticipantProperties()) {
      qos.properties().properties().emplace_back(key, value);
    }
  }
  WaitForWhitelistedInterfaces(name, options.participant_profile, qos);
  dds::DomainParticipant* participant =
      factory->create_participant(domain, qos, options.listener, mask);
  if (participant == nullptr) {
    throw std::runtime_error(
        name + ": cannot create a participant with profile " +
        options.participant_profile +
        (identity.empty() ? std::string()
                          : " and DDS Security identity " + identity + " of " +
                                options.security_dir +
                                " (the files passed the checks: see Fast "
                                "DDS's log above)"));
  }
  return participant;
}

}  // namespace

std::string SecurityIdentity(const std::string& name,
                             const NodeOptions& options) {
  if (!options.identity.empty()) return options.identity;
  return name.rfind("tendril-", 0) == 0 ? name.substr(8) : name;
}

dds::DomainParticipant* CreateParticipant(const std::string& name,
                                          const NodeOptions& options,
                                          const dds::StatusMask& mask) {
  dds::DomainParticipantFactory* factory =
      dds::DomainParticipantFactory::get_instance();
  // Fast DDS itself reads FASTRTPS_DEFAULT_PROFILES_FILE; without it, the
  // project's file.
  if (std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    const char* env = std::getenv("TENDRIL_PROFILES");
    const std::string path = env != nullptr
                                 ? env
                                 : std::string(TENDRIL_SOURCE_DIR) +
                                       "/deploy/profiles/tendril_profiles.xml";
    if (!Exists(path) ||
        factory->load_XML_profiles_file(path) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(name + ": cannot load the QoS profiles " + path);
    }
  }
  LoadExtraProfiles(name, Env("TENDRIL_PARTICIPANT_PROFILES"), factory);
  int domain = options.domain_id;
  if (domain < 0) {
    if (const char* env = std::getenv("TENDRIL_DOMAIN_ID")) {
      const std::optional<long> id = ParseInteger(env);
      if (!id || *id < 0 || *id > 232) {
        throw std::runtime_error(name + ": TENDRIL_DOMAIN_ID='" + env +
                                 "' is not a domain id from 0 to 232");
      }
      domain = static_cast<int>(*id);
    }
  }
  return CreateFromProfile(name, options, domain, factory, mask);
}

Node::Node(const std::string& name, const NodeOptions& options) : name_(name) {
  participant_ = CreateParticipant(name, options);
  domain_id_ = participant_->get_domain_id();
  // Readers listen for data only, writers not at all: their match changes
  // reach these listeners.
  MatchLog* match_log = MatchLogIfAsked();
  if (match_log != nullptr) match_log->LogCreated();
  publisher_ =
      participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT, match_log,
                                     dds::StatusMask::publication_matched());
  subscriber_ =
      participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT, match_log,
                                      dds::StatusMask::subscription_matched());
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error(name + ": cannot create publisher/subscriber");
  }
}

Node::~Node() {
  if (participant_ == nullptr) return;
  for (auto it = readers_.rbegin(); it != readers_.rend(); ++it) {
    subscriber_->delete_datareader(*it);
  }
  for (auto it = writers_.rbegin(); it != writers_.rend(); ++it) {
    publisher_->delete_datawriter(*it);
  }
  if (subscriber_ != nullptr) participant_->delete_subscriber(subscriber_);
  if (publisher_ != nullptr) participant_->delete_publisher(publisher_);
  for (auto it = topic_order_.rbegin(); it != topic_order_.rend(); ++it) {
    participant_->delete_topic(*it);
  }
  dds::DomainParticipantFactory::get_instance()->delete_participant(
      participant_);
}

dds::Topic* Node::CreateTopic(const std::string& name, dds::TypeSupport type) {
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK &&
      participant_->find_type(type.get_type_name()).empty()) {
    throw std::runtime_error(name_ + ": cannot register type " +
                             type.get_type_name());
  }
  dds::Topic* topic = participant_->create_topic(name, type.get_type_name(),
                                                 dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error(name_ + ": cannot create topic " + name);
  }
  topics_[name] = topic;
  topic_order_.push_back(topic);
  return topic;
}

dds::DataWriter* Node::CreateWriter(dds::Topic* topic,
                                    const std::string& profile) {
  dds::DataWriter* w =
      publisher_->create_datawriter_with_profile(topic, profile);
  if (w == nullptr) {
    throw std::runtime_error(name_ + ": cannot create a writer of " +
                             topic->get_name() + " with profile " + profile);
  }
  writers_.push_back(w);
  return w;
}

dds::DataReader* Node::CreateReader(dds::Topic* topic,
                                    const std::string& profile,
                                    DataSignal* signal) {
  dds::DataReader* r = subscriber_->create_datareader_with_profile(
      topic, profile, signal, dds::StatusMask::data_available());
  if (r == nullptr) {
    throw std::runtime_error(name_ + ": cannot create a reader of " +
                             topic->get_name() + " with profile " + profile);
  }
  readers_.push_back(r);
  return r;
}

void NodeArgs::AddTo(ArgParser* parser) {
  parser->Flag("--local", &local);
  parser->Text("--profile", &profile);
  parser->Integer("--domain", &domain, 0, 232);
  parser->Text("--security", &security);
  parser->Text("--identity", &identity);
}

NodeOptions NodeArgs::options() const {
  if (local && !profile.empty()) {
    throw std::invalid_argument(
        "--local and --profile both choose the participant profile: give one");
  }
  NodeOptions o;
  if (local) {
    o.participant_profile = "tendril_participant_local";
  } else if (!profile.empty()) {
    o.participant_profile = profile;
  } else if (const std::string env = Env("TENDRIL_PARTICIPANT"); !env.empty()) {
    o.participant_profile = env;
  }
  o.domain_id = static_cast<int>(domain);
  o.security_dir = !security.empty() ? security : Env("TENDRIL_SECURITY");
  o.identity = !identity.empty() ? identity : Env("TENDRIL_IDENTITY");
  return o;
}

}  // namespace tendril::services
