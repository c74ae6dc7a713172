// CDR bytes of a wire message exactly as Fast DDS puts them on the wire (with the
// 4-byte encapsulation header), for recording.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace maglev::transport {

/// `out` receives the bytes; its capacity is reused. The type support and the scratch payload are
/// kept per thread, so a steady stream of messages (the recorder's, ~10^3/s) allocates nothing
/// once the largest has been seen: per-message allocations on Fast DDS listener threads, freed
/// on another thread, were what made the supervisor's resident memory creep (tests/soak).
template <class PubSubType>
void serialize_cdr(const typename PubSubType::type& message, std::vector<std::uint8_t>& out) {
  thread_local PubSubType type;
  thread_local eprosima::fastrtps::rtps::SerializedPayload_t payload;
  const std::uint32_t size =
      type.getSerializedSizeProvider(const_cast<typename PubSubType::type*>(&message))();
  if (payload.max_size < size) payload.reserve(size);
  payload.length = 0;
  payload.pos = 0;
  if (!type.serialize(const_cast<typename PubSubType::type*>(&message), &payload)) {
    throw std::runtime_error("CDR serialisation failed for " + std::string(type.getName()));
  }
  out.assign(payload.data, payload.data + payload.length);
}

/// The inverse of serialize_cdr; the scratch payload is kept per thread as there, so the
/// recorder's thread, which splits every trace batch, allocates nothing here either.
template <class PubSubType>
bool deserialize_cdr(const std::uint8_t* data, std::size_t size, typename PubSubType::type& out) {
  thread_local PubSubType type;
  thread_local eprosima::fastrtps::rtps::SerializedPayload_t payload;
  if (payload.max_size < size) payload.reserve(static_cast<std::uint32_t>(size));
  std::copy(data, data + size, payload.data);
  payload.length = static_cast<std::uint32_t>(size);
  payload.pos = 0;
  return type.deserialize(&payload, &out);
}

}  // namespace maglev::transport
