// What to look at first when the supervisor never hears of this controller: each endpoint's
// matches, and the QoS policy a peer's endpoint refused it for.
#pragma once

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>

namespace raw_dds {

namespace dds = eprosima::fastdds::dds;

/// On Fast DDS's discovery threads, never on the sample path: a line to stderr each time.
void log_matched(const dds::DataReader& reader, const dds::SubscriptionMatchedStatus& status);
void log_incompatible(const dds::DataReader& reader, const dds::RequestedIncompatibleQosStatus& s);

/// Every writer of this program gets one.
struct WriterLog : dds::DataWriterListener {
  void on_publication_matched(dds::DataWriter* writer,
                              const dds::PublicationMatchedStatus& status) override;
  void on_offered_incompatible_qos(dds::DataWriter* writer,
                                   const dds::OfferedIncompatibleQosStatus& status) override;
};

}  // namespace raw_dds
