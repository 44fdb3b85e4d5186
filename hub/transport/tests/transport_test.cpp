// The DDS layer alone, in one process: typed write/take, QoS behaviour the protocol relies on,
// typed errors, and clean teardown (this binary also runs under valgrind: hub_transport_leaks).
#include "hub/protocol/codec.hpp"
#include "hub/protocol/inbox.hpp"
#include "hub/runtime/report_batch.hpp"
#include "hub/runtime/waiter.hpp"
#include "hub/transport/waitset.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <set>
#include <thread>

namespace swashplate::transport {
namespace {

using namespace std::chrono_literals;

constexpr uint32_t kDomain = 61;

template <class W>
void awaitMatch(const W& writer, uint32_t n) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (writer.matchedReaders() < n && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(5ms);
  ASSERT_GE(writer.matchedReaders(), n);
}

// A command and a report writer with a reader each, in one participant, matched.
struct ControlEndpoints {
  explicit ControlEndpoints(uint32_t domain)
      : p(domain, "loopback"),
        topics(p),
        commands(p, topics.step_command, QosProfile::Command),
        command_reader(p, topics.step_command, QosProfile::Command),
        reports(p, topics.step_report, QosProfile::Command),
        report_reader(p, topics.step_report, QosProfile::Command) {
    awaitMatch(commands, 1);
    awaitMatch(reports, 1);
  }
  DomainParticipant p;
  protocol::Topics topics;
  Writer<swashplate_StepCommand> commands;
  Reader<swashplate_StepCommand> command_reader;
  Writer<swashplate_StepReport> reports;
  Reader<swashplate_StepReport> report_reader;
};

TEST(Transport, KeepAllDeliversEveryStepInOrder) {
  DomainParticipant p(kDomain, "loopback");
  protocol::Topics topics(p);
  Writer<swashplate_SurfaceKinematics> w(p, topics.kinematics, QosProfile::StepData);
  Reader<swashplate_SurfaceKinematics> r(p, topics.kinematics, QosProfile::StepData);
  awaitMatch(w, 1);
  constexpr int kSteps = 200;  // more than any default KEEP_LAST depth: nothing may be lost
  for (int n = 0; n < kSteps; ++n) {
    protocol::SurfaceSample s{"blade", "", protocol::Tag{1, n, 0, static_cast<uint64_t>(n)}, 0.001 * n,
                              std::vector<double>(19 * 10, static_cast<double>(n))};
    protocol::publishKinematics(w, protocol::view(s));
  }
  WaitSet ws(p);
  ws.attach(r.condition(), 1);
  std::vector<int> steps;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (steps.size() < kSteps && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    r.take([&](const swashplate_SurfaceKinematics& k, const dds_sample_info_t&) {
      auto s = protocol::decode(k);
      EXPECT_EQ(s.surface, "blade");
      EXPECT_EQ(s.data.size(), 190u);
      EXPECT_EQ(s.data[7], static_cast<double>(s.tag.step));
      steps.push_back(s.tag.step);
    });
  }
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(kSteps));
  for (int n = 0; n < kSteps; ++n) EXPECT_EQ(steps[static_cast<std::size_t>(n)], n);
}

// Two runs on one domain: a reader of another participant must not stand in for the one a
// writer waits for (a matched-reader count would say "1 of 1" here).
TEST(Transport, MatchedParticipantsNameWhoseReadersAreMatched) {
  DomainParticipant writer_side(kDomain, "loopback"), wanted(kDomain, "loopback"), other_run(kDomain, "loopback");
  protocol::Topics tw(writer_side), twanted(wanted), tother(other_run);
  Writer<swashplate_SurfaceLoads> w(writer_side, tw.loads, QosProfile::StepData);
  const dds_guid_t wanted_guid = participantGuid(wanted.handle()), other_guid = participantGuid(other_run.handle());
  EXPECT_FALSE(sameGuid(wanted_guid, other_guid));
  EXPECT_TRUE(sameGuid(participantGuid(w.handle()), participantGuid(writer_side.handle())));
  Reader<swashplate_SurfaceLoads> r_other(other_run, tother.loads, QosProfile::StepData);
  awaitMatch(w, 1);
  EXPECT_EQ(w.matchedReaders(), 1u);
  EXPECT_TRUE(coversAll(w.matchedParticipants(), {other_guid}));
  EXPECT_FALSE(coversAll(w.matchedParticipants(), {wanted_guid}));
  EXPECT_FALSE(coversAll(w.matchedParticipants(), {other_guid, wanted_guid}));
  Reader<swashplate_SurfaceLoads> r_wanted(wanted, twanted.loads, QosProfile::StepData);
  awaitMatch(w, 2);
  const auto matched = w.matchedParticipants();
  EXPECT_EQ(matched.size(), 2u);
  EXPECT_TRUE(coversAll(matched, {wanted_guid, other_guid}));
  EXPECT_TRUE(coversAll(matched, {}));
}

TEST(Transport, LatchedConfigReachesALateReader) {
  DomainParticipant p(kDomain, "loopback");
  protocol::Topics topics(p);
  Writer<swashplate_RunConfig> w(p, topics.run_config, QosProfile::Latched);
  const std::string payload("\x00\x01\x02 binary", 10);
  protocol::publish(w, protocol::RunConfig{"run", 3, "hash", "schema", payload});
  Reader<swashplate_RunConfig> late(p, topics.run_config, QosProfile::Latched);  // created after the write
  WaitSet ws(p);
  ws.attach(late.condition(), 1);
  std::optional<protocol::RunConfig> got;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!got && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    late.take([&](const swashplate_RunConfig& c, const dds_sample_info_t&) { got = protocol::decode(c); });
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(got->epoch, 3u);
  EXPECT_EQ(got->case_pb, payload);
}

TEST(Transport, LostWriterIsSeenAsAnInstanceStateChange) {
  DomainParticipant p(kDomain, "loopback");
  protocol::Topics topics(p);
  Reader<swashplate_Participant> r(p, topics.participant, QosProfile::Announcement);
  bool alive_seen = false, gone_seen = false;
  {
    Writer<swashplate_Participant> w(p, topics.participant, QosProfile::Announcement);
    protocol::publish(w, protocol::Announcement{"aero", "aero", "null", "host", 1, "v", "h"});
    WaitSet ws(p);
    ws.attach(r.condition(), 1);
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (!alive_seen && std::chrono::steady_clock::now() < deadline) {
      ws.wait(100ms);
      r.take([&](const swashplate_Participant& a, const dds_sample_info_t&) { alive_seen = std::string(a.name) == "aero"; });
    }
  }  // the writer goes: its instance is disposed/unregistered
  WaitSet ws(p);
  ws.attach(r.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (!gone_seen && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    r.take([](const swashplate_Participant&, const dds_sample_info_t&) {},
           [&](const swashplate_Participant& a, const dds_sample_info_t& info) {
             gone_seen = std::string(a.name) == "aero" && info.instance_state != DDS_IST_ALIVE;
           });
  }
  EXPECT_TRUE(alive_seen);
  EXPECT_TRUE(gone_seen);
}

TEST(Transport, TwoWritersOfOneKeyAreBothSeen) {
  // How a duplicate participant name is noticed: both announcements must reach the reader.
  DomainParticipant p(kDomain, "loopback");
  protocol::Topics topics(p);
  Writer<swashplate_Participant> a(p, topics.participant, QosProfile::Announcement);
  Writer<swashplate_Participant> b(p, topics.participant, QosProfile::Announcement);
  protocol::publish(a, protocol::Announcement{"aero", "aero", "null", "h", 1, "v", "x"});
  protocol::publish(b, protocol::Announcement{"aero", "aero", "null", "h", 2, "v", "x"});
  Reader<swashplate_Participant> r(p, topics.participant, QosProfile::Announcement);  // late: both arrive at once
  WaitSet ws(p);
  ws.attach(r.condition(), 1);
  std::set<dds_instance_handle_t> writers;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (writers.size() < 2 && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    r.take([&](const swashplate_Participant&, const dds_sample_info_t& info) { writers.insert(info.publication_handle); });
  }
  EXPECT_EQ(writers.size(), 2u);
}

TEST(Transport, ErrorsAreTypedAndNameTheOperation) {
  try {
    check(DDS_RETCODE_TIMEOUT, "wait for the moon");
    FAIL();
  } catch (const DdsTimeout& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_TIMEOUT);
    EXPECT_NE(std::string(e.what()).find("wait for the moon"), std::string::npos);
  }
  EXPECT_THROW(check(DDS_RETCODE_BAD_PARAMETER, "x"), DdsBadParameter);
  EXPECT_THROW(check(DDS_RETCODE_ERROR, "x"), DdsError);
  EXPECT_EQ(check(5, "positive values pass through"), 5);
  // A real failing call: a writer on a deleted (invalid) entity.
  DomainParticipant p(kDomain, "loopback");
  EXPECT_THROW(check(dds_write(123456789, nullptr), "write to nowhere"), DdsError);
}

TEST(Transport, UnknownProfileIsAClearError) {
  try {
    (void)profileXml("/no/such/profile.xml");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/profile.xml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'loopback' or 'lan'"), std::string::npos);
  }
}

TEST(Transport, GuardConditionWakesAWaitSet) {
  DomainParticipant p(kDomain, "loopback");
  GuardCondition g(p);
  WaitSet ws(p);
  ws.attach(g.handle(), 7);
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    g.trigger();
  });
  const auto woke = ws.wait(5s);
  t.join();
  ASSERT_EQ(woke.size(), 1u);
  EXPECT_EQ(woke[0], 7);
  EXPECT_TRUE(ws.wait(10ms).size() == 1) << "a guard stays triggered until cleared";
  g.clear();
  EXPECT_TRUE(ws.wait(10ms).empty());
}

// A wait sleeps on, and drains, only the conditions of its mask; a sample of another reader stays
// in that reader until a wait that wants it starts. A query condition triggers only for the
// samples its filter accepts. (Own domain: runtime::Waiter is what every server loop sleeps in.)
TEST(Transport, WaiterWakesOnlyForItsMask) {
  ControlEndpoints endpoints(95);
  auto& [p, topics, commands, command_reader, reports, report_reader] = endpoints;
  runtime::Waiter waiter(p);
  std::vector<protocol::Action> taken;
  int report_drains = 0, reports_taken = 0;
  const auto command_bit = waiter.watch(command_reader.condition(), [&] {
    command_reader.take(
        [&](const swashplate_StepCommand& c, const dds_sample_info_t&) { taken.push_back(protocol::decode(c).action); });
  });
  const dds_entity_t finish_only = command_reader.queryCondition([](const void* sample) {
    return static_cast<const swashplate_StepCommand*>(sample)->action == swashplate_FINISH;
  });
  const auto report_bit = waiter.watch(report_reader.condition(), [&] {
    ++report_drains;
    reports_taken += static_cast<int>(report_reader.take([](const swashplate_StepReport&, const dds_sample_info_t&) {}));
  });

  protocol::publish(reports, protocol::StepReport{"aero", protocol::Tag{1, 0, 0, 1}, protocol::Action::Advance,
                                                  protocol::Status::Ok, {}, 0.0, "", {}, {}});
  WaitSet arrived(p);
  arrived.attach(report_reader.condition(), 0);
  ASSERT_EQ(arrived.wait(10s).size(), 1u) << "the report never arrived";
  // Masked out: the waiting report neither ends this wait nor is drained, not even by the
  // final look at the mask when the deadline passes (poll longer than the wait).
  EXPECT_FALSE(waiter.waitUntil([&] { return reports_taken > 0; }, runtime::Clock::now() + 200ms, 10s,
                                [&] { return command_bit; }));
  EXPECT_EQ(report_drains, 0);
  // A wait that wants it drains it at once.
  EXPECT_TRUE(waiter.waitUntil([&] { return reports_taken == 1; }, runtime::Clock::now() + 10s, 10s,
                               [&] { return report_bit; }));

  const auto publish = [&](protocol::Action a) {
    protocol::publish(commands, protocol::StepCommand{protocol::Tag{1, 0, 0, 1}, 0.0, 0.1, a, protocol::Scheme::Serial, {}, {}, 1});
  };
  WaitSet any_command(p);
  any_command.attach(command_reader.condition(), 0);
  publish(protocol::Action::Advance);
  ASSERT_EQ(any_command.wait(10s).size(), 1u) << "the ADVANCE never arrived";
  EXPECT_EQ(dds_triggered(finish_only), 0) << "the filter refuses an ADVANCE";
  publish(protocol::Action::Finish);
  WaitSet finish(p);
  finish.attach(finish_only, 0);
  ASSERT_EQ(finish.wait(10s).size(), 1u) << "the query condition triggers for a FINISH";
  ASSERT_TRUE(waiter.waitUntil([&] { return taken.size() == 2; }, runtime::Clock::now() + 10s, 250ms,
                               [&] { return command_bit; }));
  EXPECT_EQ(taken[0], protocol::Action::Advance);
  EXPECT_EQ(taken[1], protocol::Action::Finish);
  EXPECT_EQ(dds_triggered(finish_only), 0) << "nothing unread is left";
}

// Step windows (docs/PROTOCOL.md): a command's step count and a batched report's later steps
// cross DDS intact, and a ReportBatch writes held reports as one sample, in step order.
TEST(Transport, StepWindowsAndBatchedReportsCrossDds) {
  ControlEndpoints endpoints(20);
  auto& [p, topics, commands, command_reader, reports, report_reader] = endpoints;
  protocol::publish(commands, protocol::StepCommand{protocol::Tag{7, 32, 0, 3}, 0.032, 0.001, protocol::Action::Advance,
                                                    protocol::Scheme::Serial, {"s", "a"}, {{"blade", "a"}}, 16});
  std::vector<protocol::StepReport> got;
  {
    runtime::ReportBatch batch([&](const protocol::StepReport& r) { protocol::publish(reports, r); }, 10s);
    for (int32_t step = 32; step < 35; ++step)
      batch.hold(protocol::StepReport{"a", protocol::Tag{7, step, 0, 3}, protocol::Action::Advance, protocol::Status::Ok,
                                      {}, 0.5 + step, "", {}, {}},
                 1000 + step);
    EXPECT_EQ(batch.held(), 3u);
    batch.flush();
    EXPECT_EQ(batch.held(), 0u);
  }
  std::vector<protocol::StepCommand> cmds;
  WaitSet ws(p);
  ws.attach(command_reader.condition(), 0);
  ws.attach(report_reader.condition(), 1);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((cmds.empty() || got.empty()) && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    command_reader.take([&](const swashplate_StepCommand& c, const dds_sample_info_t&) { cmds.push_back(protocol::decode(c)); });
    report_reader.take([&](const swashplate_StepReport& r, const dds_sample_info_t&) { got.push_back(protocol::decode(r)); });
  }
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].steps, 16);
  EXPECT_EQ(cmds[0].tag.step, 32);
  ASSERT_EQ(got.size(), 1u) << "three held reports go out as one sample";
  EXPECT_EQ(got[0].tag.step, 32);
  EXPECT_EQ(got[0].wall_time, 32.5);
  EXPECT_EQ(got[0].later_wall_times, (std::vector<double>{33.5, 34.5}));
  EXPECT_EQ(got[0].done_at, (std::vector<int64_t>{1032, 1033, 1034}));
}

// What a ReportBatch holds is written by its flusher thread once the hold time passes, without
// a flush; a report that does not continue the held ones (another command) writes them first.
TEST(ReportBatch, FlusherWritesHeldReportsAndBatchesOnlyConsecutiveSteps) {
  std::mutex mutex;
  std::vector<protocol::StepReport> written;
  runtime::ReportBatch batch(
      [&](const protocol::StepReport& r) {
        std::lock_guard lock(mutex);
        written.push_back(r);
      },
      20ms);
  const auto held = [](uint64_t seq, int32_t step) {
    return protocol::StepReport{"s", protocol::Tag{1, step, 0, seq}, protocol::Action::Advance, protocol::Status::Ok,
                                {}, 0.0, "", {}, {}};
  };
  batch.hold(held(4, 10), 1);
  batch.hold(held(4, 11), 2);
  batch.hold(held(5, 12), 3);  // another command: steps 10-11 go out first
  const auto count = [&] {
    std::lock_guard lock(mutex);
    return written.size();
  };
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (count() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(batch.held(), 0u);
  std::lock_guard lock(mutex);  // after held(): the flusher writes under the batch's lock, then takes this one
  ASSERT_EQ(written.size(), 2u) << "the flusher never wrote the held report of step 12";
  EXPECT_EQ(written[0].tag.step, 10);
  EXPECT_EQ(written[0].done_at, (std::vector<int64_t>{1, 2}));
  EXPECT_EQ(written[1].tag.step, 12);
  EXPECT_EQ(written[1].tag.seq, 5u);
  EXPECT_TRUE(written[1].later_wall_times.empty());
}

}  // namespace
}  // namespace swashplate::transport

namespace swashplate::protocol {
namespace {

TEST(TaggedInbox, ExactTagOnlyAndStaleDropped) {
  TaggedInbox<int> inbox;
  inbox.fence(2);
  inbox.put("a", Tag{1, 5, 0, 9}, 1);  // older epoch: fenced off
  EXPECT_EQ(inbox.size(), 0u);
  EXPECT_EQ(inbox.dropped(), 1u);
  inbox.put("a", Tag{2, 5, 0, 9}, 5);
  inbox.put("a", Tag{2, 6, 0, 10}, 6);
  inbox.put("b", Tag{2, 5, 1, 11}, 51);
  EXPECT_FALSE(inbox.take("a", TagKey{2, 5, 1}));  // iteration must match too
  EXPECT_EQ(*inbox.take("b", TagKey{2, 5, 1}), 51);
  EXPECT_EQ(*inbox.take("a", TagKey{2, 6, 0}), 6);  // not "the latest": the exact one asked for
  inbox.consumedBefore(6);
  EXPECT_FALSE(inbox.has("a", TagKey{2, 5, 0}));  // pruned
  inbox.put("a", Tag{2, 4, 0, 12}, 4);            // late arrival of a consumed step: dropped
  EXPECT_EQ(inbox.size(), 0u);
  inbox.fence(3);  // a restore raised the epoch: step numbers start over in the new epoch
  inbox.put("a", Tag{3, 0, 0, 13}, 30);
  const auto restored = inbox.take("a", TagKey{3, 0, 0});
  ASSERT_TRUE(restored.has_value());
  EXPECT_EQ(*restored, 30);
}

}  // namespace
}  // namespace swashplate::protocol
