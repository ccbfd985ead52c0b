#pragma once

// A topic type whose samples are serialized payloads, copied whole (CDR
// encapsulation header included), under any type name: lets the recorder
// and the player carry every topic without its generated type, and the
// garbage tool publish payloads no correct writer could.

#include <cstdint>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <string>
#include <vector>

namespace tendril::services {

/// Raw payloads of the type named at construction. Never fails to
/// deserialize: whatever arrived is what gets recorded.
class RawPayloadType : public eprosima::fastdds::dds::TopicDataType {
 public:
  using type = std::vector<std::uint8_t>;

  /// `max_size`: the largest payload (encapsulation included) a writer of
  /// this type will send; readers grow their buffers as needed.
  explicit RawPayloadType(const std::string& type_name,
                          std::uint32_t max_size = 4096) {
    setName(type_name.c_str());
    m_typeSize = max_size + 4;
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

}  // namespace tendril::services
