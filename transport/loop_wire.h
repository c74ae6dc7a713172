// The loop channel's plain sample to and from the generated wire type, in one place.
#pragma once

#include "transport/loop_channel.h"
#include "transport/wire_types.h"

namespace maglev::transport {

static_assert(kLoopChannels == static_cast<int>(kWireChannels),
              "the loop channel carries as many channels as the wire");

inline void to_loop_sample(const wire::PlantSample& in, LoopSample& out) {
  out.seq = in.seq();
  out.t_ns = in.t_ns();
  out.gap_m = in.gap_m();
  out.coil_current_a = in.coil_current_a();
  out.reference_m = in.reference_m();
  out.applied_voltage_v = in.applied_voltage_v();
  out.channel_count = in.channel_count();
  out.active_controller_key = in.active_controller_key();
  out.plant_mode = in.plant_mode();
  out.flags = in.flags();
}

inline void to_wire_sample(const LoopSample& in, wire::PlantSample& out) {
  out.seq(in.seq);
  out.t_ns(in.t_ns);
  out.gap_m(in.gap_m);
  out.coil_current_a(in.coil_current_a);
  out.reference_m(in.reference_m);
  out.applied_voltage_v(in.applied_voltage_v);
  out.channel_count(in.channel_count);
  out.active_controller_key(in.active_controller_key);
  out.plant_mode(in.plant_mode);
  out.flags(in.flags);
}

}  // namespace maglev::transport
