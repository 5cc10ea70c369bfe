// Type support for code that registers generated message types with Fast DDS directly (the
// codecs, the simulator service): a malformed sample off the wire is dropped and counted instead
// of throwing through Fast DDS.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <atomic>
#include <cstdint>

#include "affordflow/dds/codecs.h"

namespace affordflow::dds {

/// The generated type support with a deserialize() that never throws (fastcdr throws
/// BadParamException for e.g. a boolean byte other than 0/1, which the generated code lets escape
/// into Fast DDS), that runs `precheck` on the payload first when given (e.g. bounding sequence
/// lengths, which fastcdr does not do for sequences of structs or strings), and that counts what
/// it drops.
template <class PubSub, bool (*Precheck)(const uint8_t*, uint32_t) = nullptr>
class GuardedPubSubType : public PubSub {
 public:
  explicit GuardedPubSubType(FailureCounter failures) : failures_(std::move(failures)) {}
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    bool ok = false;
    try {
      if constexpr (Precheck != nullptr) {
        ok = Precheck(payload->data, payload->length) && PubSub::deserialize(payload, data);
      } else {
        ok = PubSub::deserialize(payload, data);
      }
    } catch (...) {
      ok = false;
    }
    if (!ok && failures_) failures_->fetch_add(1, std::memory_order_relaxed);
    return ok;
  }

 private:
  FailureCounter failures_;
};

}  // namespace affordflow::dds
