#pragma once

// A stand-in topic type whose samples are raw CDR payloads (encapsulation
// header included) under the real type's name: lets tendril-cli's
// inject-garbage publish payloads that no correct writer could, to check
// that every service drops them.

#include <cstdint>
#include <vector>

#include "tendril/services/raw_payload_type.h"

namespace tendril::services {

/// Raw payloads published as if they were samples of Real's type.
template <class Real>
class RawSampleType : public RawPayloadType {
 public:
  RawSampleType() : RawPayloadType(Real().getName(), 4092) {}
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
