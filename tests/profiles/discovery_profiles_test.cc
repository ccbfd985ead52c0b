// The discovery profiles of deploy/profiles/ load and say what
// docs/deployment.md promises: the unicast profile opens no multicast
// locator and knows its initial peers (checked on the file in the tree and
// on files that make_unicast_profile.sh writes for other addresses); the
// discovery server profiles are two servers with the GUID prefixes that
// ROS_DISCOVERY_SERVER positions 0 and 1 stand for, and the client profile
// knows both.

#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

namespace {

using eprosima::fastrtps::ParticipantAttributes;
using eprosima::fastrtps::rtps::DiscoveryProtocol;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::LocatorList_t;
using eprosima::fastrtps::xmlparser::XMLP_ret;
using eprosima::fastrtps::xmlparser::XMLProfileManager;

const std::string kProfiles =
    std::string(TENDRIL_SOURCE_DIR) + "/deploy/profiles";

// The IPv4 addresses of a locator list, as text.
std::set<std::string> Addresses(const LocatorList_t& list) {
  std::set<std::string> out;
  for (const auto& l : list) out.insert(IPLocator::ip_to_string(l));
  return out;
}

// Fills `p` with profile `name` of `file` (loaded on its own, so that two
// files defining the same profile do not clash).
void Load(const std::string& file, const std::string& name,
          ParticipantAttributes* p) {
  XMLProfileManager::DeleteInstance();
  ASSERT_EQ(XMLProfileManager::loadXMLFile(file), XMLP_ret::XML_OK) << file;
  ASSERT_EQ(XMLProfileManager::fillParticipantAttributes(name, *p, false),
            XMLP_ret::XML_OK)
      << name << " in " << file;
}

// Runs make_unicast_profile.sh with `args` into a temporary file; returns
// its path, or "" when the script failed.
std::string MakeUnicast(const std::string& args) {
  char path[] = "/tmp/tendril_unicast_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) return "";
  close(fd);
  const std::string cmd = kProfiles + "/make_unicast_profile.sh " + args +
                          " > " + path + " 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) {
    std::remove(path);
    return "";
  }
  return path;
}

void ExpectUnicastOnly(const ParticipantAttributes& p, const std::string& self,
                       const std::set<std::string>& peers) {
  const auto& b = p.rtps.builtin;
  EXPECT_EQ(b.discovery_config.discoveryProtocol, DiscoveryProtocol::SIMPLE);
  EXPECT_TRUE(b.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(p.rtps.defaultMulticastLocatorList.empty());
  EXPECT_EQ(Addresses(b.metatrafficUnicastLocatorList),
            std::set<std::string>{self});
  EXPECT_EQ(Addresses(b.initialPeersList), peers);
  for (const auto& l : b.initialPeersList) {
    EXPECT_FALSE(IPLocator::isMulticast(l));
  }
  EXPECT_FALSE(p.rtps.useBuiltinTransports);
}

TEST(DiscoveryProfilesTest, CheckedInUnicastProfileIsLoopbackWithoutMulticast) {
  ParticipantAttributes p;
  Load(kProfiles + "/tendril_unicast.xml", "tendril_participant_unicast", &p);
  ExpectUnicastOnly(p, "127.0.0.1", {"127.0.0.1"});
  EXPECT_EQ(p.rtps.userTransports.size(), 2u);  // shared memory and UDPv4
}

TEST(DiscoveryProfilesTest, GeneratedUnicastProfileListsItsPeers) {
  const std::string file =
      MakeUnicast("--no-shm 10.77.0.2 10.77.0.3 10.77.0.4");
  ASSERT_FALSE(file.empty());
  ParticipantAttributes p;
  Load(file, "tendril_participant_unicast", &p);
  ExpectUnicastOnly(p, "10.77.0.2", {"10.77.0.2", "10.77.0.3", "10.77.0.4"});
  EXPECT_EQ(p.rtps.userTransports.size(), 1u);  // UDPv4 only
  EXPECT_EQ(Addresses(p.rtps.defaultUnicastLocatorList),
            std::set<std::string>{"10.77.0.2"});
  std::remove(file.c_str());
}

TEST(DiscoveryProfilesTest, NoWhitelistKeepsTheRestForDiscoveryClients) {
  const std::string with = MakeUnicast("--no-shm 10.77.0.2 10.77.0.3");
  const std::string without =
      MakeUnicast("--no-shm --no-whitelist 10.77.0.2 10.77.0.3");
  ASSERT_FALSE(with.empty());
  ASSERT_FALSE(without.empty());
  ParticipantAttributes p;
  Load(without, "tendril_participant_unicast", &p);
  ExpectUnicastOnly(p, "10.77.0.2", {"10.77.0.2", "10.77.0.3"});
  // The whitelist is a transport setting: read the files themselves.
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_NE(read(with).find("<interfaceWhiteList>"), std::string::npos);
  EXPECT_EQ(read(without).find("<interfaceWhiteList>"), std::string::npos);
  std::remove(with.c_str());
  std::remove(without.c_str());
}

TEST(DiscoveryProfilesTest, GeneratorRefusesBadAddresses) {
  EXPECT_EQ(MakeUnicast("10.0.0.1"), "");  // no peer
  EXPECT_EQ(MakeUnicast("10.0.0.1 10.0.0.256"), "");
  EXPECT_EQ(MakeUnicast("10.0.0.1 robot.local"), "");
}

TEST(DiscoveryProfilesTest, TwoServersAndAClientOfBoth) {
  const std::string file = kProfiles + "/tendril_discovery_server.xml";
  const char* prefixes[] = {"44.53.00.5f.45.50.52.4f.53.49.4d.41",
                            "44.53.01.5f.45.50.52.4f.53.49.4d.41"};
  const char* profiles[] = {"tendril_ds_main", "tendril_ds_backup"};
  const uint32_t ports[] = {11811, 11812};
  for (int i = 0; i < 2; ++i) {
    ParticipantAttributes s;
    Load(file, profiles[i], &s);
    EXPECT_EQ(s.rtps.builtin.discovery_config.discoveryProtocol,
              DiscoveryProtocol::SERVER);
    eprosima::fastrtps::rtps::GuidPrefix_t expected;
    std::istringstream(prefixes[i]) >> expected;
    EXPECT_EQ(s.rtps.prefix, expected) << profiles[i];
    ASSERT_EQ(s.rtps.builtin.metatrafficUnicastLocatorList.size(), 1u);
    EXPECT_EQ(s.rtps.builtin.metatrafficUnicastLocatorList.begin()->port,
              ports[i]);
  }
  ParticipantAttributes c;
  Load(file, "tendril_participant_ds_client", &c);
  const auto& d = c.rtps.builtin.discovery_config;
  EXPECT_EQ(d.discoveryProtocol, DiscoveryProtocol::CLIENT);
  ASSERT_EQ(d.m_DiscoveryServers.size(), 2u);
  std::set<uint32_t> seen;
  for (const auto& server : d.m_DiscoveryServers) {
    ASSERT_EQ(server.metatrafficUnicastLocatorList.size(), 1u);
    seen.insert(server.metatrafficUnicastLocatorList.begin()->port);
  }
  EXPECT_EQ(seen, (std::set<uint32_t>{11811, 11812}));
}

}  // namespace
