// RunControl in one process on DDS domain 14: requests go through real DDS topics (a writer and
// a reader of this process's own participant), the boundary is called as the orchestrator would.
// The end-to-end behaviour with real processes is tests/integration/ctl_test.cpp.
#include "hub/orchestrator/run_control.hpp"
#include "hub/transport/domain.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <fstream>
#include <sstream>

namespace swashplate::orchestrator {
namespace {

using namespace std::chrono_literals;
using protocol::RunAction;

struct Fixture {
  explicit Fixture(std::vector<std::string> aero, std::map<std::string, std::string> active)
      : dir(std::filesystem::temp_directory_path() / ("run-control-test-" + std::to_string(::getpid()))),
        participant(14, "loopback"),
        waiter(participant),
        control(participant, waiter,
                RunIdentity{"rotor", 77, 100, 0.0, 0.01, 1.0, dir, std::move(aero), std::move(active)}),
        request_topic(participant, protocol::topic::kRunControl),
        status_topic(participant, protocol::topic::kRunStatus),
        requests(participant, request_topic, transport::QosProfile::Command),
        status(participant, status_topic, transport::QosProfile::Latched) {
    std::filesystem::remove_all(dir);
  }
  ~Fixture() { std::filesystem::remove_all(dir); }

  std::string post(RunAction action, const std::string& argument = "", const std::string& run = "rotor",
                   uint32_t epoch = 0) {
    const std::string id = "test#" + std::to_string(++count);
    protocol::publish(requests, protocol::RunRequest{id, "test", run, epoch, action, argument});
    return id;
  }

  // Sends a request, holds boundaries until it is answered, returns the reply.
  protocol::ControlReply send(RunAction action, int32_t step, const std::string& argument = "") {
    return await(post(action, argument), step);
  }

  // Holds boundaries until request `id` is answered (never send a pause: it would hold the
  // boundary); `replied` gets every id answered meanwhile.
  protocol::ControlReply await(const std::string& id, int32_t step) {
    const RunAction action = RunAction::Pause;
    std::optional<protocol::ControlReply> reply;
    const bool ok = waiter.waitUntil(
        [&] {
          control.atBoundary(step, hooks);
          status.take([&](const swashplate_RunStatus& s, const dds_sample_info_t&) {
            for (const auto& r : protocol::decode(s).replies) {
              replied.insert(r.request_id);
              if (r.request_id == id) reply = r;
            }
          });
          return reply.has_value();
        },
        runtime::Clock::now() + 5s, 20ms);
    if (!ok) return protocol::ControlReply{id, action, false, "no reply", -2};
    return *reply;
  }

  std::filesystem::path dir;
  transport::DomainParticipant participant;
  runtime::Waiter waiter;
  RunControl control;
  transport::Topic<swashplate_RunControl> request_topic;
  transport::Topic<swashplate_RunStatus> status_topic;
  transport::Writer<swashplate_RunControl> requests;
  transport::Reader<swashplate_RunStatus> status;
  int flushes = 0;
  BoundaryHooks hooks{[] {}, [this] { ++flushes; }, [] { return std::vector<protocol::ParticipantStatus>{}; }};
  int count = 0;
  std::set<std::string> replied;
};

TEST(RunControl, SwapIsRefusedNamingWhatIsMissing) {
  Fixture f({"strip", "vlm"}, {{"blade", "strip"}});
  auto r = f.send(RunAction::Swap, 3, "vlm");
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.step, 3);
  EXPECT_NE(r.reason.find("swap: not supported in this build"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("standby: vlm"), std::string::npos) << r.reason;
  r = f.send(RunAction::Swap, 3, "free_wake");
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("has no aero server 'free_wake' (aero servers: strip, vlm)"), std::string::npos) << r.reason;
}

TEST(RunControl, StopIsTakenOnceAndEverythingIsInTheEventsFile) {
  Fixture f({"aero"}, {{"blade", "aero"}});
  EXPECT_FALSE(f.send(RunAction::Resume, 5).accepted);  // not paused
  const auto stop = f.send(RunAction::Stop, 6);
  EXPECT_TRUE(stop.accepted) << stop.reason;
  EXPECT_EQ(stop.step, 6);
  EXPECT_EQ(f.flushes, 1) << "a stop writes the pending rows first";
  ASSERT_TRUE(f.control.stopped());
  EXPECT_NE(f.control.stopped()->find("at step 6"), std::string::npos) << *f.control.stopped();
  EXPECT_TRUE(f.control.atBoundary(6, f.hooks).stop);
  const auto late = f.send(RunAction::Pause, 6);
  EXPECT_FALSE(late.accepted);
  EXPECT_NE(late.reason.find("is stopping at step 6"), std::string::npos) << late.reason;
  std::ifstream in(f.dir / "events.csv");
  std::stringstream text;
  text << in.rdbuf();
  const std::string events = text.str();
  EXPECT_EQ(events.rfind("step,time,wall_clock_utc,action,result,request_id,requester,argument,reason\n", 0), 0u) << events;
  EXPECT_NE(events.find("\n5,0.05"), std::string::npos) << events;
  EXPECT_NE(events.find(",resume,refused,test#1,"), std::string::npos) << events;
  EXPECT_NE(events.find(",stop,accepted,test#2,"), std::string::npos) << events;
  EXPECT_NE(events.find(",pause,refused,test#3,"), std::string::npos) << events;
}

TEST(RunControl, RequestsForAnotherRunAreLeftToIt) {
  Fixture f({"aero"}, {{"blade", "aero"}});
  // One writer, reliable: the requests arrive in order, so once the last is answered the first
  // two were seen and left alone.
  const std::string other_run = f.post(RunAction::Stop, "", "other_run");
  const std::string other_epoch = f.post(RunAction::Stop, "", "rotor", 78);
  const std::string ours = f.post(RunAction::Resume, "", "rotor", 77);
  const auto reply = f.await(ours, 1);
  EXPECT_NE(reply.reason.find("resume: run 'rotor' is not paused"), std::string::npos) << reply.reason;
  EXPECT_FALSE(f.control.stopped());
  EXPECT_EQ(f.replied.count(other_run), 0u);
  EXPECT_EQ(f.replied.count(other_epoch), 0u);
}

}  // namespace
}  // namespace swashplate::orchestrator
