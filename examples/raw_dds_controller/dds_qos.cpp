#include "dds_qos.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <filesystem>
#include <memory>
#include <stdexcept>

namespace raw_dds {

using eprosima::fastrtps::Duration_t;

namespace {

constexpr std::uint32_t kMs = 1'000'000;  // Duration_t's nanoseconds

void add_security(dds::DomainParticipantQos& qos, const std::string& identity) {
  namespace fs = std::filesystem;
  const fs::path id = fs::absolute(identity);
  const fs::path dir = id.parent_path();
  const std::string name = id.filename().string();
  const fs::path ca = dir / "ca.pem", cert = dir / (name + ".pem"), key = dir / (name + ".key"),
                 governance = dir / "governance.p7s",
                 permissions = dir / ("permissions_" + name + ".p7s");
  for (const fs::path& f : {ca, cert, key, governance, permissions}) {
    if (!fs::exists(f)) throw std::runtime_error("identity " + identity + ": no " + f.string());
  }
  auto uri = [](const fs::path& f) { return "file://" + f.string(); };
  auto& p = qos.properties().properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(cert));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

dds::DomainParticipantQos participant_qos(const std::string& name, const std::string& interface,
                                          const std::string& identity) {
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  // The rig's processes on one host talk UDPv4 on 127.0.0.1 only (deploy/profiles/local.xml):
  // Fast DDS's default transports would announce this host's external addresses and shared
  // memory, which they never send to, so discovery would find them and nothing would match.
  // No shared-memory transport either: nothing of ours holds a lock the plant waits on.
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  if (interface != "any") udp->interfaceWhiteList.push_back(interface);
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.push_back(udp);
  // Discovery drops a killed controller after this lease, not after the default 20 s.
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration = Duration_t(2, 0);
  discovery.leaseDuration_announcementperiod = Duration_t(0, 500 * kMs);
  if (!identity.empty()) add_security(qos, identity);
  return qos;
}

dds::DataReaderQos sample_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;  // the plant offers no more
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.data_sharing().off();  // no lock of ours in memory the plant's writer takes
  return qos;
}

dds::DataWriterQos command_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;  // reliable doubles the round trip
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  qos.data_sharing().off();
  return qos;
}

dds::DataWriterQos status_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 16;
  // The readers ask for a lease of 1 s: the default (infinite) offers less and matches none.
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = Duration_t(1, 0);
  qos.liveliness().announcement_period = Duration_t(0, 250 * kMs);
  qos.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 100 * kMs);
  qos.data_sharing().off();
  return qos;
}

dds::DataReaderQos status_reader_qos() {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 16;
  qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = Duration_t(1, 0);
  qos.data_sharing().off();
  return qos;
}

dds::DataWriterQos info_writer_qos() {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;  // a recorder started later gets it
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.reliable_writer_qos().times.heartbeatPeriod = Duration_t(0, 100 * kMs);
  qos.data_sharing().off();
  return qos;
}

}  // namespace raw_dds
