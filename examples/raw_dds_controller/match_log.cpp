#include "match_log.h"

#include <cstdio>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDescription.hpp>

namespace raw_dds {
namespace {

const char* policy_name(dds::QosPolicyId_t id) {
  switch (id) {
    case dds::DURABILITY_QOS_POLICY_ID:
      return "durability";
    case dds::DEADLINE_QOS_POLICY_ID:
      return "deadline";
    case dds::LIVELINESS_QOS_POLICY_ID:
      return "liveliness";
    case dds::RELIABILITY_QOS_POLICY_ID:
      return "reliability";
    case dds::OWNERSHIP_QOS_POLICY_ID:
      return "ownership";
    case dds::DESTINATIONORDER_QOS_POLICY_ID:
      return "destination order";
    case dds::DATAREPRESENTATION_QOS_POLICY_ID:
      return "data representation";
    default:
      return "another policy";
  }
}

}  // namespace

void log_matched(const dds::DataReader& reader, const dds::SubscriptionMatchedStatus& status) {
  std::fprintf(stderr, "maglev-raw-dds-controller: %s reader: %d writer(s) matched\n",
               reader.get_topicdescription()->get_name().c_str(), status.current_count);
}

void log_incompatible(const dds::DataReader& reader, const dds::RequestedIncompatibleQosStatus& s) {
  std::fprintf(stderr,
               "maglev-raw-dds-controller: %s reader: a writer does not offer the %s this reader "
               "asks for (policy %u): not matched\n",
               reader.get_topicdescription()->get_name().c_str(), policy_name(s.last_policy_id),
               static_cast<unsigned>(s.last_policy_id));
}

void WriterLog::on_publication_matched(dds::DataWriter* writer,
                                       const dds::PublicationMatchedStatus& status) {
  std::fprintf(stderr, "maglev-raw-dds-controller: %s writer: %d reader(s) matched\n",
               writer->get_topic()->get_name().c_str(), status.current_count);
}

void WriterLog::on_offered_incompatible_qos(dds::DataWriter* writer,
                                            const dds::OfferedIncompatibleQosStatus& status) {
  std::fprintf(stderr,
               "maglev-raw-dds-controller: %s writer: a reader asks for more %s than this writer "
               "offers (policy %u): not matched\n",
               writer->get_topic()->get_name().c_str(), policy_name(status.last_policy_id),
               static_cast<unsigned>(status.last_policy_id));
}

}  // namespace raw_dds
