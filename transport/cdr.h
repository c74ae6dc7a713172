// CDR bytes of a wire message exactly as Fast DDS puts them on the wire (with the
// 4-byte encapsulation header), for recording.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace maglev::transport {

template <class PubSubType>
void serialize_cdr(const typename PubSubType::type& message, std::vector<std::uint8_t>& out) {
  PubSubType type;
  const std::uint32_t size =
      type.getSerializedSizeProvider(const_cast<typename PubSubType::type*>(&message))();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!type.serialize(const_cast<typename PubSubType::type*>(&message), &payload)) {
    throw std::runtime_error("CDR serialisation failed for " + std::string(type.getName()));
  }
  out.assign(payload.data, payload.data + payload.length);
}

template <class PubSubType>
bool deserialize_cdr(const std::uint8_t* data, std::size_t size, typename PubSubType::type& out) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::copy(data, data + size, payload.data);
  payload.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&payload, &out);
}

}  // namespace maglev::transport
