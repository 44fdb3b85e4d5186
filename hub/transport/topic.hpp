// Typed topics, readers and writers over idlc-generated C types.
#pragma once

#include "hub/transport/dds_error.hpp"
#include "hub/transport/domain.hpp"
#include "hub/transport/entity.hpp"
#include "hub/transport/matching.hpp"
#include "hub/transport/qos.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace swashplate::transport {

// Binds an idlc C type to its descriptor. Specialized for each protocol type with
// SWASHPLATE_TOPIC_TYPE (hub/protocol/topics.hpp), so transport itself stays generic.
template <class T>
struct TopicType;

#define SWASHPLATE_TOPIC_TYPE(CType)                                                 \
  template <>                                                                        \
  struct swashplate::transport::TopicType<CType> {                                   \
    static const dds_topic_descriptor_t* descriptor() noexcept { return &CType##_desc; } \
  }

template <class T>
class Topic {
 public:
  Topic(const DomainParticipant& participant, std::string name) : name_(std::move(name)) {
    entity_ = Entity(check(dds_create_topic(participant.handle(), TopicType<T>::descriptor(), name_.c_str(),
                                            nullptr, nullptr),
                           fmt::format("create topic '{}'", name_)));
  }
  dds_entity_t handle() const noexcept { return entity_.handle(); }
  const std::string& name() const noexcept { return name_; }

 private:
  std::string name_;
  Entity entity_;
};

template <class T>
class Writer {
 public:
  Writer(const DomainParticipant& participant, const Topic<T>& topic, QosProfile profile,
         std::chrono::milliseconds lease = std::chrono::seconds(4))
      : topic_name_(topic.name()) {
    const Qos qos(profile, lease);
    entity_ = Entity(check(dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr),
                           fmt::format("create writer on '{}'", topic_name_)));
  }

  void write(const T& sample) const {
    check(dds_write(entity_.handle(), &sample), fmt::format("write to '{}'", topic_name_));
  }

  // Ends the instance that `key_sample`'s key fields name: readers see it NOT_ALIVE_DISPOSED and a
  // late-joining reader no longer gets its last (latched) value.
  void dispose(const T& key_sample) const {
    check(dds_dispose(entity_.handle(), &key_sample), fmt::format("dispose an instance of '{}'", topic_name_));
  }

  // Readers this writer will deliver to. Reliable delivery to a reader is guaranteed only once it
  // is matched here. The count is per domain (other runs' readers count too): to wait for a run's
  // own readers use matchedParticipants (hub/transport/matching.hpp).
  uint32_t matchedReaders() const {
    dds_publication_matched_status_t status{};
    check(dds_get_publication_matched_status(entity_.handle(), &status),
          fmt::format("publication matched status of '{}'", topic_name_));
    return status.current_count;
  }

  // The DDS participants of the readers matched now, one entry per reader.
  std::vector<dds_guid_t> matchedParticipants() const { return matchedReaderParticipants(entity_.handle()); }

  dds_entity_t handle() const noexcept { return entity_.handle(); }
  const std::string& topicName() const noexcept { return topic_name_; }

 private:
  std::string topic_name_;
  Entity entity_;
};

template <class T>
class Reader {
 public:
  Reader(const DomainParticipant& participant, const Topic<T>& topic, QosProfile profile,
         std::chrono::milliseconds lease = std::chrono::seconds(4))
      : topic_name_(topic.name()) {
    const Qos qos(profile, lease, Endpoint::Reader);
    entity_ = Entity(check(dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr),
                           fmt::format("create reader on '{}'", topic_name_)));
    // Level-triggered while anything (data or an instance-state change) is unread: we always take.
    condition_ = check(dds_create_readcondition(entity_.handle(), DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                                                      DDS_ANY_INSTANCE_STATE),
                       fmt::format("create read condition on '{}'", topic_name_));
  }

  // Takes everything available. `on_data(const T&, const dds_sample_info_t&)` sees valid samples;
  // `on_state(const T& key_fields, const dds_sample_info_t&)` sees instance-state changes (a lost
  // or disposed writer), whose non-key fields are meaningless. Returns the number of samples taken.
  template <class OnData, class OnState>
  std::size_t take(OnData&& on_data, OnState&& on_state) {
    constexpr std::size_t kBatch = 16;
    std::size_t total = 0;
    for (;;) {
      std::array<void*, kBatch> buffers{};
      std::array<dds_sample_info_t, kBatch> infos{};
      const dds_return_t n = check(dds_take(entity_.handle(), buffers.data(), infos.data(), kBatch, kBatch),
                                   fmt::format("take from '{}'", topic_name_));
      // Return the loan even when a callback throws.
      struct LoanGuard {
        dds_entity_t reader;
        void** buffers;
        dds_return_t n;
        ~LoanGuard() {
          if (n > 0) (void)dds_return_loan(reader, buffers, n);
        }
      } guard{entity_.handle(), buffers.data(), n};
      for (dds_return_t i = 0; i < n; ++i) {
        const auto& sample = *static_cast<const T*>(buffers[static_cast<std::size_t>(i)]);
        const auto& info = infos[static_cast<std::size_t>(i)];
        if (info.valid_data)
          on_data(sample, info);
        else
          on_state(sample, info);
      }
      total += static_cast<std::size_t>(n);
      if (static_cast<std::size_t>(n) < kBatch) return total;
    }
  }

  template <class OnData>
  std::size_t take(OnData&& on_data) {
    return take(std::forward<OnData>(on_data), [](const T&, const dds_sample_info_t&) {});
  }

  // A condition that triggers only for unread samples `filter` accepts (it runs on the DDS
  // receive thread: keep it to a field test). A child of the reader, deleted with it.
  dds_entity_t queryCondition(dds_querycondition_filter_fn filter) const {
    return check(dds_create_querycondition(entity_.handle(),
                                           DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE, filter),
                 fmt::format("create query condition on '{}'", topic_name_));
  }

  // The DDS participant (GUID) a writer matched with this reader belongs to; nothing once the
  // writer is gone (its process ended or its lease expired). Identifies a run's orchestrator.
  std::optional<dds_guid_t> writerParticipant(dds_instance_handle_t publication) const {
    dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(entity_.handle(), publication);
    if (!endpoint) return std::nullopt;
    const dds_guid_t key = endpoint->participant_key;
    dds_builtintopic_free_endpoint(endpoint);
    return key;
  }

  uint32_t matchedWriters() const {
    dds_subscription_matched_status_t status{};
    check(dds_get_subscription_matched_status(entity_.handle(), &status),
          fmt::format("subscription matched status of '{}'", topic_name_));
    return status.current_count;
  }

  dds_entity_t handle() const noexcept { return entity_.handle(); }
  // Attach this to a WaitSet to wake when something arrives.
  dds_entity_t condition() const noexcept { return condition_; }
  const std::string& topicName() const noexcept { return topic_name_; }

 private:
  std::string topic_name_;
  Entity entity_;
  dds_entity_t condition_ = 0;  // child of the reader: deleted with it
};

}  // namespace swashplate::transport
