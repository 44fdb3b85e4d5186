// Which DDS participants an endpoint is matched with.
//
// A writer's matched-reader count is per domain: with a second run on the same domain (disjoint
// participant names, docs/PROTOCOL.md) the other run's readers count too, so "N matched readers"
// can hold before this run's own reader is matched, and a volatile sample written then is lost
// for it. Waiting for readers of named participants (their GUIDs, learnt from their
// announcements or from the run configuration's writer) is exact.
#pragma once

#include <dds/dds.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace swashplate::transport {

inline bool sameGuid(const dds_guid_t& a, const dds_guid_t& b) noexcept {
  return std::memcmp(a.v, b.v, sizeof a.v) == 0;
}

// The participants (GUIDs) of the readers `writer` is matched with now, one entry per reader.
std::vector<dds_guid_t> matchedReaderParticipants(dds_entity_t writer);

// The GUID of a participant (or of any entity's participant) of this process.
dds_guid_t participantGuid(dds_entity_t entity);

// True when every one of `wanted` has at least one reader in `matched`.
inline bool coversAll(const std::vector<dds_guid_t>& matched, const std::vector<dds_guid_t>& wanted) {
  return std::all_of(wanted.begin(), wanted.end(), [&](const dds_guid_t& w) {
    return std::any_of(matched.begin(), matched.end(), [&](const dds_guid_t& m) { return sameGuid(m, w); });
  });
}

}  // namespace swashplate::transport
