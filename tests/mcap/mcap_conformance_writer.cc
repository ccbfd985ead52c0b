// Writes the MCAP files the conformance test checks with the MCAP
// project's own reader: ours_{zstd,lz4,none,unchunked}.mcap in OUT_DIR,
// each with ROS 2 String, Point and Image messages in hand-encoded CDR
// (little-endian XCDR1, encapsulation header included) and ros2msg
// schemas (Image with its Header and Time dependencies).
//
//   mcap_conformance_writer OUT_DIR

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tendril/mcap/mcap_error.h"
#include "tendril/mcap/mcap_writer.h"

namespace {

using tendril::mcap::McapWriter;
using tendril::mcap::McapWriterOptions;

// A CDR stream: alignment counts from after the 4-byte encapsulation.
class Cdr {
 public:
  Cdr() : b_{0x00, 0x01, 0x00, 0x00} {}
  void Align(std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0);
  }
  void U8(std::uint8_t v) { b_.push_back(v); }
  void U32(std::uint32_t v) {
    Align(4);
    for (int i = 0; i < 4; ++i)
      b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void I32(std::int32_t v) { U32(static_cast<std::uint32_t>(v)); }
  void F64(double v) {
    Align(8);
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    for (int i = 0; i < 8; ++i)
      b_.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
  }
  void Str(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void Bytes(const std::vector<std::uint8_t>& d) {
    U32(static_cast<std::uint32_t>(d.size()));
    b_.insert(b_.end(), d.begin(), d.end());
  }
  const std::vector<std::uint8_t>& bytes() const { return b_; }

 private:
  std::vector<std::uint8_t> b_;
};

constexpr const char* kImageSchema =
    "std_msgs/Header header\n"
    "uint32 height\n"
    "uint32 width\n"
    "string encoding\n"
    "uint8 is_bigendian\n"
    "uint32 step\n"
    "uint8[] data\n"
    "=========================================================================="
    "======\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "=========================================================================="
    "======\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

void WriteFile(const std::string& path, McapWriterOptions o) {
  o.chunk_size = 2000;
  McapWriter w(path, o);
  const auto s_str = w.AddSchema("std_msgs/msg/String", "ros2msg",
                                 std::string("string data\n"));
  const auto s_pt =
      w.AddSchema("geometry_msgs/msg/Point", "ros2msg",
                  std::string("float64 x\nfloat64 y\nfloat64 z\n"));
  const auto s_img = w.AddSchema("sensor_msgs/msg/Image", "ros2msg",
                                 std::string(kImageSchema));
  const std::string qos =
      "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n"
      "  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n"
      "  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n"
      "  liveliness: 1\n  liveliness_lease_duration:\n    sec: 2147483647\n"
      "    nsec: 4294967295\n  avoid_ros_namespace_conventions: false\n";
  const auto c_str = w.AddChannel(s_str, "/tendril/text", "cdr",
                                  {{"offered_qos_profiles", qos}});
  const auto c_pt = w.AddChannel(s_pt, "/tendril/point", "cdr",
                                 {{"offered_qos_profiles", qos}});
  const auto c_img = w.AddChannel(s_img, "/tendril/image", "cdr",
                                  {{"offered_qos_profiles", qos}});
  for (std::uint32_t i = 0; i < 120; ++i) {
    const std::uint64_t t =
        3'000'000'000ull + 1'000'000ull * i - (i % 6 == 5 ? 3'000'000 : 0);
    Cdr c;
    std::uint16_t channel = c_str;
    if (i % 3 == 1) {
      channel = c_pt;
      c.F64(i * 0.25);
      c.F64(-1.0 * i);
      c.F64(1.0 / (i + 1));
    } else if (i % 10 == 2) {
      channel = c_img;
      c.I32(static_cast<std::int32_t>(t / 1'000'000'000));
      c.U32(static_cast<std::uint32_t>(t % 1'000'000'000));
      c.Str("tip_camera");
      c.U32(6);
      c.U32(8);
      c.Str("rgb8");
      c.U8(0);
      c.U32(24);
      std::vector<std::uint8_t> px(6 * 24);
      for (std::size_t k = 0; k < px.size(); ++k)
        px[k] = static_cast<std::uint8_t>(k * 3 + i);
      c.Bytes(px);
    } else {
      c.Str("hello " + std::to_string(i) + std::string(i % 17, '!'));
    }
    w.WriteMessage(channel, i, t, t - 1000, c.bytes());
  }
  w.WriteMetadata({"conformance", {{"writer", "tendril_mcap"}}});
  w.Close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mcap_conformance_writer OUT_DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  try {
    WriteFile(dir + "/ours_zstd.mcap", {.compression = "zstd"});
    WriteFile(dir + "/ours_lz4.mcap", {.compression = "lz4"});
    WriteFile(dir + "/ours_none.mcap", {.compression = ""});
    WriteFile(dir + "/ours_unchunked.mcap", {.use_chunks = false});
  } catch (const tendril::mcap::McapError& e) {
    std::fprintf(stderr, "mcap_conformance_writer: %s\n", e.what());
    return 1;
  }
  return 0;
}
