// Every profile of deploy/profiles/tendril_profiles.xml loads, and each kind
// of topic gets the QoS the deployment promises. No DDS entity is created:
// the profiles are read through Fast DDS's XML profile manager.

#include <fastrtps/attributes/ParticipantAttributes.h>
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <gtest/gtest.h>

#include <string>

namespace {

using eprosima::fastrtps::ParticipantAttributes;
using eprosima::fastrtps::PublisherAttributes;
using eprosima::fastrtps::SubscriberAttributes;
using eprosima::fastrtps::xmlparser::XMLP_ret;
using eprosima::fastrtps::xmlparser::XMLProfileManager;
namespace dds = eprosima::fastdds::dds;

class ProfilesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string path = std::string(TENDRIL_SOURCE_DIR) +
                             "/deploy/profiles/tendril_profiles.xml";
    ASSERT_EQ(XMLProfileManager::loadXMLFile(path), XMLP_ret::XML_OK) << path;
  }

  static PublisherAttributes Writer(const std::string& name) {
    PublisherAttributes a;
    EXPECT_EQ(XMLProfileManager::fillPublisherAttributes(name, a, false),
              XMLP_ret::XML_OK)
        << name;
    return a;
  }
  static SubscriberAttributes Reader(const std::string& name) {
    SubscriberAttributes a;
    EXPECT_EQ(XMLProfileManager::fillSubscriberAttributes(name, a, false),
              XMLP_ret::XML_OK)
        << name;
    return a;
  }
};

TEST_F(ProfilesTest, ParticipantsLoadWithStatistics) {
  for (const char* name :
       {"tendril_participant", "tendril_participant_local"}) {
    ParticipantAttributes p;
    ASSERT_EQ(XMLProfileManager::fillParticipantAttributes(name, p, false),
              XMLP_ret::XML_OK)
        << name;
    EXPECT_FALSE(p.rtps.useBuiltinTransports) << name;
    EXPECT_EQ(p.rtps.userTransports.size(), 2u) << name;
    bool statistics = false;
    for (const auto& prop : p.rtps.properties.properties()) {
      statistics |=
          prop.name() == "fastdds.statistics" && !prop.value().empty();
    }
    EXPECT_TRUE(statistics) << name;
  }
  ParticipantAttributes missing;
  EXPECT_NE(XMLProfileManager::fillParticipantAttributes("no_such_profile",
                                                         missing, false),
            XMLP_ret::XML_OK);
}

TEST_F(ProfilesTest, SensorsAreBestEffortKeepLast) {
  const auto w = Writer("sensor_writer");
  const auto r = Reader("sensor_reader");
  EXPECT_EQ(w.qos.m_reliability.kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(r.qos.m_reliability.kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(w.topic.historyQos.kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(r.topic.historyQos.kind, dds::KEEP_LAST_HISTORY_QOS);
}

TEST_F(ProfilesTest, KnotsAreReliableKeepAll) {
  EXPECT_EQ(Writer("knot_writer").qos.m_reliability.kind,
            dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(Writer("knot_writer").topic.historyQos.kind,
            dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(Reader("knot_reader").topic.historyQos.kind,
            dds::KEEP_ALL_HISTORY_QOS);
  EXPECT_EQ(Reader("knot_reader").qos.m_reliability.kind,
            dds::RELIABLE_RELIABILITY_QOS);
}

TEST_F(ProfilesTest, MeshAndStatusAreLatched) {
  const auto w = Writer("latched_writer");
  const auto r = Reader("latched_reader");
  EXPECT_EQ(w.qos.m_reliability.kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.qos.m_durability.kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(r.qos.m_reliability.kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.qos.m_durability.kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w.topic.historyQos.kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.topic.historyQos.depth, 1);
  EXPECT_EQ(r.topic.historyQos.depth, 1);
  // The mesh reader keeps more than one sample: a snapshot must survive the
  // per-frame deltas that follow it until it is taken.
  const auto m = Reader("mesh_reader");
  EXPECT_EQ(m.qos.m_reliability.kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(m.qos.m_durability.kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(m.topic.historyQos.kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_GT(m.topic.historyQos.depth, 1);
  // The fused mesh per block: a late joiner gets the newest whole snapshot
  // (up to ~70 parts) and the deltas after it from the writer's history.
  const auto bw = Writer("blocks_writer");
  const auto br = Reader("blocks_reader");
  for (const auto* q : {&bw.qos.m_reliability, &br.qos.m_reliability}) {
    EXPECT_EQ(q->kind, dds::RELIABLE_RELIABILITY_QOS);
  }
  EXPECT_EQ(bw.qos.m_durability.kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(br.qos.m_durability.kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_GE(bw.topic.historyQos.depth, 128);
  EXPECT_GE(br.topic.historyQos.depth, bw.topic.historyQos.depth);
}

TEST_F(ProfilesTest, CommandsHaveADeadline) {
  for (const auto& d : {Writer("command_writer").qos.m_deadline.period,
                        Reader("command_reader").qos.m_deadline.period}) {
    EXPECT_EQ(d.seconds, 0);
    EXPECT_EQ(d.nanosec, 20000000u);
  }
  EXPECT_EQ(Writer("request_writer").qos.m_reliability.kind,
            dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(Reader("request_reader").qos.m_reliability.kind,
            dds::RELIABLE_RELIABILITY_QOS);
}

}  // namespace
