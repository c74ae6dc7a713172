// The QoS of this controller's participant and endpoints, set in code as idl/PROTOCOL.md
// ("Writing a controller in another language") lists them: no XML profile of the project is
// loaded, so what must match is visible here, one function per endpoint.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

namespace raw_dds {

namespace dds = eprosima::fastdds::dds;

/// A participant named `name` on UDPv4 only, bound to `interface` (an IPv4 address; "any": every
/// interface); with `identity` ("DIR/NAME" of deploy/security/make-lab-pki.sh), DDS Security's
/// built-in plugins configured with it. Throws std::runtime_error when a file of the identity is
/// missing.
dds::DomainParticipantQos participant_qos(const std::string& name, const std::string& interface,
                                          const std::string& identity);

dds::DataReaderQos sample_reader_qos();   ///< plant/sample
dds::DataWriterQos command_writer_qos();  ///< controller/command
dds::DataWriterQos status_writer_qos();   ///< controller/status
dds::DataReaderQos status_reader_qos();   ///< controller/status (another process with our id)
dds::DataWriterQos info_writer_qos();     ///< controller/info

}  // namespace raw_dds
