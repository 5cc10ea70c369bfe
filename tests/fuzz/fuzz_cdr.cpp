// libFuzzer target of the CDR decoders (samples off the wire and in bags): every codec decodes
// the bytes to a packet or an error Status; never a crash, a hang, a leak or an allocation the
// bytes cannot justify (a sequence length of 4 G in a 40-byte sample).
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "affordflow/dds/codecs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace affordflow;
  static std::vector<std::unique_ptr<dds::TopicCodec>> codecs = [] {
    std::vector<std::unique_ptr<dds::TopicCodec>> all;
    for (const auto& type : dds::codec_port_types())
      all.push_back(dds::make_codec_for_port_type(type));
    return all;
  }();
  for (auto& codec : codecs) {
    Packet packet;
    const Status s = codec->decode_cdr(data, size, &packet);
    if (!s.ok() && s.message().empty()) std::abort();
  }
  return 0;
}
