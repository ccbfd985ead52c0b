#include "tendril/services/shm_participant_id.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace tendril::services {
namespace {

namespace fs = std::filesystem;

class ShmParticipantIdTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tendril_shm_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Touch(const std::string& name) { std::ofstream(dir_ / name) << "x"; }
  fs::path dir_;
};

TEST(WellKnownUnicastPorts, MatchTheRtpsFormula) {
  // RTPS 2.2 §9.6.1.1: PB + DG*domain + d1 + PG*id, d3 for user traffic.
  EXPECT_EQ(WellKnownUnicastPorts(0, 0).metatraffic, 7410);
  EXPECT_EQ(WellKnownUnicastPorts(0, 0).user, 7411);
  EXPECT_EQ(WellKnownUnicastPorts(41, 2).metatraffic, 17664);
  EXPECT_EQ(WellKnownUnicastPorts(41, 2).user, 17665);
}

TEST_F(ShmParticipantIdTest, EmptyDirectoryGivesZero) {
  EXPECT_EQ(UnusedShmParticipantId(3, dir_.string()), 0);
}

TEST_F(ShmParticipantIdTest, SkipsIdsWithAnyPortFile) {
  // Domain 3: id 0 uses 8160/8161, id 1 8162/8163, id 2 8164/8165.
  Touch("fastrtps_port8160_el");  // a live or killed owner
  Touch("fastrtps_port8163");     // a segment someone still maps
  EXPECT_EQ(UnusedShmParticipantId(3, dir_.string()), 2);
  // Another domain's files do not count.
  EXPECT_EQ(UnusedShmParticipantId(4, dir_.string()), 0);
}

TEST_F(ShmParticipantIdTest, OtherFilesDoNotCount) {
  Touch("fastrtps_8a77787c38fa0e9d");
  Touch("fastrtps_port81600");  // a different port number
  EXPECT_EQ(UnusedShmParticipantId(3, dir_.string()), 0);
}

TEST_F(ShmParticipantIdTest, AllTakenGivesMinusOne) {
  for (int id = 0; id < 4; ++id) {
    Touch("fastrtps_port" + std::to_string(WellKnownUnicastPorts(3, id).user));
  }
  EXPECT_EQ(UnusedShmParticipantId(3, dir_.string(), 4), -1);
  EXPECT_EQ(UnusedShmParticipantId(3, dir_.string(), 5), 4);
}

TEST_F(ShmParticipantIdTest, MissingDirectoryGivesZero) {
  EXPECT_EQ(UnusedShmParticipantId(3, (dir_ / "absent").string()), 0);
}

}  // namespace
}  // namespace tendril::services
