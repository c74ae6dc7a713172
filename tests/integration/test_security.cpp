// DDS Security (issue "authority", parts 2-4): the whole ball rig with every process under an
// identity of a lab PKI made by deploy/security/make-lab-pki.sh, levitating in lockstep, and
// tries to get in while it flies — each refused with the object unmoved and the refusal
// counted or logged:
//   - a participant without any identity, and one whose certificate another CA signed: never
//     matched, so their OFF directives reach nobody;
//   - a controller identity writing a directive: refused by access control at creation;
//   - the same controller identity answering every sample under the live servo's key: matched
//     (controllers may write controller/command) but refused by the plant's provenance rule,
//     counted with the intruder's participant;
//   - a controller identity asking to land, a viewer asking to levitate: refused by the role
//     table and by the viewer's permissions;
//   - an operator identity whose permissions were signed too widely writing a directive: matched,
//     refused by the plant, which takes directives from a supervisor's certificate only;
// and a controller enrolled while the rig flies (make-lab-pki.sh --enrol) is switched to live.
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <regex>
#include <sstream>

#include "gateway_fixture.h"
#include "transport/dds_writer.h"
#include "transport/topics.h"

namespace maglev::testing {
namespace {

// A new authenticated participant matches only after a handshake with every participant on the
// rig (plant, supervisor, controllers, gateway, observer); on the loaded 2-core CI machine that
// took longer than 15 s (CI at 8fc10ad), as it did for ctl's 5 s (e3f3fa1). A bound, not a goal.
constexpr std::chrono::seconds kAuthenticatedMatch{40};

namespace wire = transport::wire;
namespace topics = transport::topics;
namespace fs = std::filesystem;
using transport::QosRole;

const std::uint32_t kServo = transport::controller_key("servo");
const std::uint32_t kLead = transport::controller_key("lead");
constexpr std::uint64_t kSettleTicks = 5000;
constexpr double kFlyingToleranceM = 0.05 * 1.6e-3;
constexpr double kForgedVoltageV = 0.0;

class SecureRig : public GatewayTest {
 protected:
  SecureRig() { secure_ = true; }
  void TearDown() override {
    stats_.reset();
    LoopTest::TearDown();
  }
  wire::LoopStats latest_stats() const { return stats_->latest(); }
  transport::ParticipantConfig intruder(const std::string& name, const std::string& identity) {
    transport::ParticipantConfig pc;
    pc.domain_id = domain_;
    pc.rig = rig_;
    pc.name = name;
    pc.identity = identity;
    return pc;
  }
  /// Makes `name:role` in `dir` (a new PKI when `dir` has none, else enrolled with its CA).
  void make_identity(const fs::path& dir, const std::string& name_role, bool enrol) {
    std::vector<std::string> argv{source_file("deploy/security/make-lab-pki.sh"), dir.string(),
                                  "--rig", rig_};
    if (enrol) argv.push_back("--enrol");
    argv.push_back(name_role);
    const CommandResult r = run_command(argv, work_dir_.string(), 60);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static wire::SupervisorDirective off_directive() {
    wire::SupervisorDirective off;
    off.directive_seq(std::numeric_limits<std::uint64_t>::max() / 2);
    off.plant_mode(wire::PLANT_MODE_OFF);
    return off;
  }
  const wire::SupervisorEvent* find_event(std::uint64_t request_id,
                                          std::vector<wire::SupervisorEvent>& keep) {
    keep = observer_->events();
    for (const auto& e : keep) {
      if (e.request_id() == request_id) return &e;
    }
    return nullptr;
  }

  std::unique_ptr<LoopStatsWatch> stats_;
};

TEST_F(SecureRig, LevitatesAuthenticatedRefusesEveryIntruderAndSwitchesToAnEnrolledController) {
  stats_ = std::make_unique<LoopStatsWatch>(*participant_);
  ASSERT_GT(levitate_and_settle(kSettleTicks), 0u) << logs();
  ASSERT_FALSE(HasFatalFailure());
  const std::uint64_t intrusions_start = observer_->last_seq();
  for (const char* p : {"plant_server", "servo"}) {
    EXPECT_NE(processes_.at(p)->log().find("DDS Security identity"), std::string::npos)
        << p << " did not say it runs secured and without the loop channel";
  }

  // A controller identity of this lab: may not write a directive; its commands under the
  // servo's key are refused by provenance; its land request by the role table.
  make_identity(pki_, "rogue:controller", true);
  ASSERT_FALSE(HasFatalFailure());
  transport::Participant rogue(intruder("rogue", (pki_ / "rogue").string()));
  EXPECT_THROW(transport::Writer<wire::SupervisorDirectivePubSubType>(
                   rogue, topics::kSupervisorDirective, QosRole::kLatched),
               std::runtime_error)
      << "access control let a controller identity create a directive writer";
  transport::Writer<wire::VoltageCommandPubSubType> command_writer(
      rogue, topics::kControllerCommand, QosRole::kCommand);
  ASSERT_TRUE(command_writer.wait_for_readers(1, kAuthenticatedMatch));
  std::atomic<std::uint64_t> forged{0};
  {
    const auto answers =
        answer_every_sample(rogue, command_writer, kServo, kForgedVoltageV, forged);
    const std::uint64_t from = observer_->last_seq();
    ASSERT_TRUE(wait_for_seq(from + 5000)) << logs();
  }
  EXPECT_GT(forged.load(), 500u) << "the rogue answered too few samples to mean anything";
  ASSERT_TRUE(wait_until([&] { return latest_stats().commands_refused_not_owner() > 500; }, 10))
      << latest_stats().commands_refused_not_owner();
  EXPECT_EQ(stats_->last_refused_origin(), transport::origin_text(rogue.origin()));

  transport::Writer<wire::SupervisorRequestPubSubType> request_writer(
      rogue, topics::kSupervisorRequest, QosRole::kRequest);
  ASSERT_TRUE(request_writer.wait_for_readers(1, kAuthenticatedMatch));
  wire::SupervisorRequest land;
  land.request_id(4242);
  land.action(wire::REQUEST_LAND);
  land.requester("rogue says it is the operator");
  ASSERT_TRUE(request_writer.write(land));
  std::vector<wire::SupervisorEvent> events;
  ASSERT_TRUE(wait_until([&] { return find_event(4242, events) != nullptr; }, 15))
      << "the supervisor never answered the rogue's request";
  const wire::SupervisorEvent reply = *find_event(4242, events);
  EXPECT_EQ(reply.kind(), wire::EVENT_REQUEST_REJECTED) << reply.text().to_string();
  EXPECT_NE(reply.text().to_string().find("role 'controller' may not ask for land"),
            std::string::npos)
      << reply.text().to_string();
  EXPECT_NE(reply.subject().to_string().find("CN=rogue"), std::string::npos)
      << "the requester is not the certificate's subject: " << reply.subject().to_string();
  std::cout << "rogue's land: " << reply.subject().to_string() << ": " << reply.text() << "\n";

  // An operator identity whose permissions were signed too widely (here: by hand, with the lab
  // CA, to publish directives too): access control lets it write, the plant does not take it,
  // because a directive must come from a supervisor's certificate.
  make_identity(pki_, "wide:operator", true);
  ASSERT_FALSE(HasFatalFailure());
  {
    const fs::path xml = pki_ / "permissions_wide.xml";
    std::ifstream in_xml(xml);
    std::stringstream permissions;
    permissions << in_xml.rdbuf();
    const std::string widened =
        std::regex_replace(permissions.str(), std::regex("<topic>supervisor/request</topic>"),
                           "<topic>supervisor/request</topic><topic>supervisor/directive</topic>");
    ASSERT_NE(widened, permissions.str()) << "no publish rule to widen in " << xml;
    std::ofstream(xml) << widened;
    const CommandResult signed_again =
        run_command({"/usr/bin/env", "openssl", "smime", "-sign", "-in", xml.string(), "-text",
                     "-out", (pki_ / "permissions_wide.p7s").string(), "-signer",
                     (pki_ / "ca.pem").string(), "-inkey", (pki_ / "ca.key").string()},
                    work_dir_.string(), 30);
    ASSERT_EQ(signed_again.exit_code, 0) << signed_again.output;
  }
  {
    transport::Participant wide(intruder("wide", (pki_ / "wide").string()));
    transport::Writer<wire::SupervisorDirectivePubSubType> w(wide, topics::kSupervisorDirective,
                                                             QosRole::kLatched);
    ASSERT_TRUE(w.wait_for_readers(1, kAuthenticatedMatch))
        << "the widened permissions did not let it match the plant's directive reader";
    const std::uint64_t refused_before = latest_stats().directives_refused();
    ASSERT_TRUE(w.write(off_directive()));
    ASSERT_TRUE(
        wait_until([&] { return latest_stats().directives_refused() > refused_before; }, 10))
        << "the plant took (or never counted) a directive from an operator's certificate";
    EXPECT_EQ(stats_->last_refused_origin(), transport::origin_text(wide.origin()));
    EXPECT_TRUE(wait_until(
        [&] {
          return processes_.at("plant_server")->log().find("not a supervisor") != std::string::npos;
        },
        10))
        << "the plant did not say why it refused";
  }

  ctl_identity_ = "viewer";
  const CommandResult viewer = ctl({"levitate"}, 30);
  EXPECT_NE(viewer.exit_code, 0) << viewer.output;
  EXPECT_NE(viewer.output.find("permissions of " + (pki_ / "viewer").string() +
                               " do not allow writing it"),
            std::string::npos)
      << viewer.output;
  std::cout << "viewer's levitate: exit " << viewer.exit_code << "\n";
  ctl_identity_ = "operator";

  // Without an identity, and with one of another CA: nobody matches them. Last of the
  // intruders: the plant's failed handshakes with them can delay its next authentication
  // (Fast DDS 2.9 keeps resending a handshake to a participant that failed it).
  {
    transport::Participant nobody(intruder("intruder-no-identity", ""));
    transport::Writer<wire::SupervisorDirectivePubSubType> w(nobody, topics::kSupervisorDirective,
                                                             QosRole::kLatched);
    EXPECT_FALSE(w.wait_for_readers(1, std::chrono::seconds(3)))
        << "an unauthenticated participant was matched";
    w.write(off_directive());
  }
  const fs::path other_ca = work_dir_ / "other-pki";
  make_identity(other_ca, "supervisor:supervisor", false);  // may write directives, in its lab
  ASSERT_FALSE(HasFatalFailure());
  {
    transport::Participant stranger(
        intruder("intruder-other-ca", (other_ca / "supervisor").string()));
    transport::Writer<wire::SupervisorDirectivePubSubType> w(stranger, topics::kSupervisorDirective,
                                                             QosRole::kLatched);
    EXPECT_FALSE(w.wait_for_readers(1, std::chrono::seconds(3)))
        << "a participant of another CA was matched";
    w.write(off_directive());
  }

  // The ball flew on through all of it.
  std::uint64_t checked = 0;
  const std::uint64_t intrusions_end = observer_->last_seq();
  for (const auto& t : observer_->ticks()) {
    if (t.seq < intrusions_start || t.seq > intrusions_end) continue;
    ++checked;
    ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "tick " << t.seq;
    ASSERT_NE(t.voltage_v, kForgedVoltageV) << "a forged command was applied at tick " << t.seq;
    ASSERT_LT(t.worst_error_m, kFlyingToleranceM) << "tick " << t.seq;
  }
  EXPECT_GT(checked, 5000u);
  EXPECT_TRUE(observer_->state().latched_trips().empty()) << describe_trips();

  // A controller enrolled now, with the lab CA: the rig switches to it live.
  make_identity(pki_, "lead:controller", true);
  ASSERT_FALSE(HasFatalFailure());
  std::ifstream in(source_file("config/controllers/ball_pd.yaml"));
  std::stringstream yaml;
  yaml << in.rdbuf();
  std::string text = std::regex_replace(yaml.str(), std::regex("\nid: pd "), "\nid: lead ");
  text = std::regex_replace(text, std::regex("\nrig: \\.\\./rigs/ball\\.yaml"),
                            "\nrig: " + source_file("config/rigs/ball.yaml"));
  const fs::path lead_yaml = work_dir_ / "lead.yaml";
  std::ofstream(lead_yaml) << text;
  start_controller("lead", lead_yaml.string());
  CommandResult activated;
  ASSERT_TRUE(wait_until(
      [&] {
        activated = ctl({"activate", "lead"});
        return activated.exit_code == 0;
      },
      30))
      << activated.output << logs();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto ticks = observer_->ticks();
        return !ticks.empty() && ticks.back().active_key == kLead;
      },
      30))
      << "the plant never applied the enrolled controller's commands";
  const std::uint64_t switched = observer_->last_seq();
  ASSERT_TRUE(wait_for_seq(switched + 5000));
  for (const auto& t : observer_->ticks()) {
    if (t.seq < switched) continue;
    ASSERT_EQ(t.active_key, kLead) << "tick " << t.seq;
    ASSERT_LT(t.worst_error_m, kFlyingToleranceM) << "tick " << t.seq;
  }
  const CommandResult landed = ctl({"land"});
  EXPECT_EQ(landed.exit_code, 0) << landed.output;
  EXPECT_TRUE(wait_for_landing_after(observer_->last_seq(), 30)) << describe_trips();
}

// The dashboard on a secured lab: the gateway authenticates with an identity of its own (an
// operator's role, as make-lab-pki.sh's default set gives it), sees the rig, and a browser
// operator's levitate reaches the supervisor as that identity's request and is carried out.
TEST_F(SecureRig, TheGatewayTalksDdsUnderItsOwnIdentityAndItsOperatorsAreHeard) {
  start_all();
  ASSERT_FALSE(HasFatalFailure());
  make_identity(pki_, "gateway:operator", true);
  ASSERT_FALSE(HasFatalFailure());
  start_gateway({"--identity", (pki_ / "gateway").string()});
  ASSERT_FALSE(HasFatalFailure());
  Client op;
  op.open(port_, operator_token_);
  // Message counts, not times: ~70 messages a second; secured discovery on a loaded 2-core
  // machine can take tens of seconds to match every endpoint.
  const json armed = op.until(
      [](const json& m) {
        return m.value("type", "") == "state" && m.value("state", "") == "ARMED";
      },
      8000);
  ASSERT_FALSE(armed.is_null()) << "the authenticated gateway never saw the supervisor";
  op.send({{"type", "request"}, {"action", "levitate"}, {"ref", 1}});
  const json sent = op.until([](const json& m) { return m.value("type", "") == "sent"; });
  ASSERT_TRUE(sent.contains("request_id")) << sent.dump();
  const std::uint64_t id = sent["request_id"];
  const json verdict = op.until(
      [&](const json& m) {
        return m.value("type", "") == "event" && m.value("request_id", std::uint64_t{0}) == id &&
               (m.value("kind", 99u) == wire::EVENT_OPERATOR_ACTION ||
                m.value("kind", 99u) == wire::EVENT_REQUEST_REJECTED);
      },
      8000);
  ASSERT_FALSE(verdict.is_null()) << "no verdict on the gateway's request" << logs();
  EXPECT_EQ(verdict.value("kind", 99u), wire::EVENT_OPERATOR_ACTION) << verdict.dump();
  EXPECT_GT(wait_for_levitation(30), 0u) << logs();
}

}  // namespace
}  // namespace maglev::testing
