#pragma once

// A stand-in topic type whose samples are raw CDR payloads (encapsulation
// header included) under the real type's name: lets tendril-cli's
// inject-garbage publish payloads that no correct writer could, to check
// that every service drops them.

#include <cstdint>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <vector>

namespace tendril::services {

/// Raw payloads published as if they were samples of Real's type.
template <class Real>
class RawSampleType : public eprosima::fastdds::dds::TopicDataType {
 public:
  using type = std::vector<std::uint8_t>;

  RawSampleType() {
    Real real;
    setName(real.getName());
    m_typeSize = 4096;
    m_isGetKeyDefined = false;
  }
  bool serialize(
      void* data,
      eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const type& bytes = *static_cast<type*>(data);
    if (bytes.size() > payload->max_size) return false;
    if (!bytes.empty()) std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload,
                   void* data) override {
    static_cast<type*>(data)->assign(payload->data,
                                     payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(
      void* data) override {
    return [data] {
      return static_cast<std::uint32_t>(static_cast<type*>(data)->size());
    };
  }
  void* createData() override { return new type(); }
  void deleteData(void* data) override { delete static_cast<type*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*,
              bool) override {
    return false;
  }
};

/// Payloads no correct writer sends: an unknown encapsulation, a valid
/// little-endian header with a body cut short, and a header followed by a
/// std_msgs/Header and a sequence that claims 2^31 − 1 elements.
inline std::vector<std::vector<std::uint8_t>> UndecodablePayloads() {
  return {
      {0xab, 0xcd, 0x00, 0x00, 0x01, 0x02, 0x03},
      {0x00, 0x01, 0x00, 0x00, 0x07, 0x00},
      {0x00, 0x01, 0x00, 0x00,                           // CDR little endian
       0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,   // stamp
       0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,   // frame_id ""
       0xff, 0xff, 0xff, 0x7f, 0x00, 0x00, 0x00, 0x00},  // huge sequence
  };
}

}  // namespace tendril::services
