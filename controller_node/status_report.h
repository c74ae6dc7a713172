#pragma once

#include <string>

#include "controller_node/controller_host.h"

namespace maglev::controller_node {

/// Fills a ControllerStatus from the host's identity and a snapshot of its loop. Separate from
/// the host so the 10 Hz message (with its bounded strings) is built off the loop thread.
void fill_status(const ControllerHost& host, const std::string& description,
                 const HostSnapshot& snapshot, wire::ControllerStatus& status);

/// One human-readable line for the HostEvent bits raised in a status period, with the counters
/// that quantify them (logged by the status thread, never by the loop).
std::string describe_events(std::uint32_t events, const HostSnapshot& snapshot);

}  // namespace maglev::controller_node
