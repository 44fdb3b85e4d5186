#include "hub/transport/matching.hpp"

#include "hub/transport/dds_error.hpp"

namespace swashplate::transport {

std::vector<dds_guid_t> matchedReaderParticipants(dds_entity_t writer) {
  // The count can grow between the two calls: ask again with room for the new ones.
  std::vector<dds_instance_handle_t> handles(16);
  for (;;) {
    const dds_return_t n = check(dds_get_matched_subscriptions(writer, handles.data(), handles.size()),
                                 "matched subscriptions of a writer");
    if (static_cast<std::size_t>(n) <= handles.size()) {
      handles.resize(static_cast<std::size_t>(n));
      break;
    }
    handles.resize(static_cast<std::size_t>(n) + 16);
  }
  std::vector<dds_guid_t> participants;
  participants.reserve(handles.size());
  for (const dds_instance_handle_t h : handles) {
    // Null when that reader went away since: it is simply not matched any more.
    dds_builtintopic_endpoint_t* endpoint = dds_get_matched_subscription_data(writer, h);
    if (!endpoint) continue;
    participants.push_back(endpoint->participant_key);
    dds_builtintopic_free_endpoint(endpoint);
  }
  return participants;
}

dds_guid_t participantGuid(dds_entity_t entity) {
  dds_guid_t guid{};
  check(dds_get_guid(check(dds_get_participant(entity), "participant of an entity"), &guid), "GUID of a participant");
  return guid;
}

}  // namespace swashplate::transport
