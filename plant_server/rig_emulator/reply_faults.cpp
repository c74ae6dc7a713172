#include "plant_server/rig_emulator/reply_faults.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace maglev::plant_server {

ReplyFaults::ReplyFaults(const ReplyFaultRates& rates)
    : rates_(rates), delay_ns_(std::llround(rates.delay_us * 1e3)), rng_(rates.seed) {
  for (double rate : {rates.drop, rates.corrupt, rates.duplicate}) {
    if (!(rate >= 0.0 && rate <= 1.0)) {
      throw std::invalid_argument("fault rate " + std::to_string(rate) + " is outside [0, 1]");
    }
  }
  if (rates.drop + rates.corrupt + rates.duplicate > 1.0) {
    throw std::invalid_argument("the fault rates add up to more than 1");
  }
  if (!(rates.delay_us >= 0.0)) throw std::invalid_argument("the reply delay must be >= 0");
}

int ReplyFaults::apply(std::span<std::uint8_t> reply) {
  ++counters_.replies;
  int copies = 1;
  const double r = uniform_(rng_);
  if (r < rates_.drop) {
    ++counters_.dropped;
    copies = 0;
  } else if (r < rates_.drop + rates_.corrupt) {
    ++counters_.corrupted;
    const std::uint64_t bit = rng_() % (reply.size() * 8);
    reply[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  } else if (r < rates_.drop + rates_.corrupt + rates_.duplicate) {
    ++counters_.duplicated;
    copies = 2;
  }
  if (delay_ns_ > 0 && copies > 0) ++counters_.delayed;
  return copies;
}

}  // namespace maglev::plant_server
