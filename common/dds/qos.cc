#include "common/dds/qos.h"

namespace dfc::dds {

Qos MakeQos(const transport::TopicQos& topic) {
  Qos qos(dds_create_qos());
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(topic.max_blocking.count()));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, topic.depth);
  if (topic.durability == transport::Durability::kTransientLocal) {
    dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
    // What a late reader gets: the newest sample of each key, however deep the live history.
    dds_qset_durability_service(qos.get(), /*service_cleanup_delay=*/0, DDS_HISTORY_KEEP_LAST,
                                /*history_depth=*/1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  }
  return qos;
}

}  // namespace dfc::dds
