#include "tools/experiment/runner.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "config/yaml_map.h"
#include "supervisor/names.h"
#include "supervisor/supervisor_client.h"
#include "tools/process/child_process.h"
#include "transport/dds_reader.h"
#include "transport/participant.h"
#include "transport/wire_types.h"

namespace maglev::experiment {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using process::ChildProcess;
namespace msg = transport::wire;

/// Follows the plant's ticks on plant/trace (lossless, 100 ticks a batch): the latest tick, and
/// since which tick every channel has been within a band of its reference while levitating —
/// what hold and settle steps wait on, in plant time rather than wall time.
class TickWatch {
 public:
  explicit TickWatch(transport::Participant& p)
      : reader_(p, transport::topics::kPlantTrace, transport::QosRole::kTrace,
                [this](const msg::PlantTrace& t, const auto&) { on_trace(t); }) {}

  std::uint64_t last_seq() const {
    std::lock_guard lock(mutex_);
    return seen_ ? last_seq_ : 0;
  }
  bool seen() const {
    std::lock_guard lock(mutex_);
    return seen_;
  }
  Clock::time_point last_arrival() const {
    std::lock_guard lock(mutex_);
    return last_arrival_;
  }
  /// Starts judging ticks against `band_m` from now on.
  void set_band(double band_m) {
    std::lock_guard lock(mutex_);
    band_m_ = band_m;
    in_band_since_ = 0;
    in_band_ = false;
  }
  /// Ticks in a row, up to the latest, within the band (0 when the latest is outside).
  std::uint64_t ticks_in_band() const {
    std::lock_guard lock(mutex_);
    return in_band_ ? last_seq_ - in_band_since_ + 1 : 0;
  }

 private:
  void on_trace(const msg::PlantTrace& t) {
    std::lock_guard lock(mutex_);
    for (const auto& s : t.samples()) {
      if (seen_ && s.seq() <= last_seq_) continue;
      seen_ = true;
      last_seq_ = s.seq();
      bool ok = s.plant_mode() == msg::PLANT_MODE_LEVITATE;
      for (std::uint32_t c = 0; ok && c < s.channel_count(); ++c)
        ok = std::abs(s.gap_m()[c] - s.reference_m()[c]) <= band_m_;
      if (ok && !in_band_) in_band_since_ = s.seq();
      in_band_ = ok;
    }
    last_arrival_ = Clock::now();
  }

  mutable std::mutex mutex_;
  bool seen_ = false;
  std::uint64_t last_seq_ = 0;
  Clock::time_point last_arrival_ = Clock::now();
  double band_m_ = 0.0;
  bool in_band_ = false;
  std::uint64_t in_band_since_ = 0;
  transport::Reader<msg::PlantTracePubSubType> reader_;
};

/// A failure of the run: its message names the step (file:line) it happened at.
struct RunFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

class Run {
 public:
  Run(const ExperimentFile& e, const CheckedExperiment& checked, const RunOptions& o)
      : e_(e), checked_(checked), o_(o), mode_(o.mode.empty() ? e.mode : o.mode) {
    std::filesystem::create_directories(o_.out_dir);
    if (!e_.attach) {  // attached, the rig's own processes log and record
      std::filesystem::create_directories(logs_dir());
      std::filesystem::create_directories(recordings_dir());
    }
  }

  RunResult go() {
    RunResult result;
    result.clock_mode = mode_;
    try {
      if (!e_.attach) start_rig();
      transport::ParticipantConfig config;
      config.domain_id = o_.domain;
      config.rig = checked_.rig_name;
      config.name = "maglev-experiment";
      participant_ = std::make_unique<transport::Participant>(config);
      char host[64] = {};
      ::gethostname(host, sizeof host - 1);
      client_ = std::make_unique<supervisor::SupervisorClient>(*participant_,
                                                               "experiment@" + std::string(host));
      ticks_ = std::make_unique<TickWatch>(*participant_);
      arm();
      for (const auto& step : e_.sequence) {
        run_step(step);
        check_alive(step);
      }
      result.completed = true;
    } catch (const std::exception& failure) {
      result.failure = failure.what();
      o_.say("FAILED: " + result.failure);
      land_if_floating();
    }
    result.label_seq = label_seq_;
    if (client_) {
      if (auto s = client_->state()) recorded_path_ = s->recording_path().to_string();
    }
    ticks_.reset();
    client_.reset();
    participant_.reset();
    stop_rig();
    result.recording = find_recording();
    return result;
  }

 private:
  std::filesystem::path logs_dir() const { return o_.out_dir / "logs"; }
  std::filesystem::path recordings_dir() const { return o_.out_dir / "recordings"; }
  double ts() const { return checked_.sample_period_s; }
  std::string at(const SequenceStep& s) const {
    return e_.path.string() + ":" + std::to_string(s.line) + ": ";
  }

  void start(const std::string& name, std::vector<std::string> argv) {
    argv.insert(argv.begin(), (o_.bin_dir / argv.front()).string());
    argv.erase(argv.begin() + 1);
    if (o_.domain >= 0) {
      argv.push_back("--domain");
      argv.push_back(std::to_string(o_.domain));
    }
    const auto log = logs_dir() / (name + ".log");
    processes_.push_back(std::make_unique<ChildProcess>(name, argv, "", log.string()));
    o_.say("started " + name + " (pid " + std::to_string(processes_.back()->pid()) + ", log " +
           log.string() + ")");
  }

  void start_rig() {
    std::vector<std::string> tags{"--tag", "experiment=" + e_.name, "--tag", "paper=" + e_.paper};
    auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
      a.insert(a.end(), b.begin(), b.end());
      return a;
    };
    std::vector<std::string> who;
    if (!o_.operator_name.empty()) who = {"--operator", o_.operator_name};
    // The recorder first and stopped last: the file holds the landing and every process's
    // last word. Tick 0 waits for both plant/trace readers, so the file starts at seq 0.
    start("recorder", with(with({"maglev-recorder", "--config", e_.supervisor_path.string(),
                                 "--recordings-dir", recordings_dir().string()},
                                tags),
                           who));
    start("supervisor",
          with(with({"supervisor", "run", "--config", e_.supervisor_path.string(), "--recorder",
                     "process", "--recordings-dir", recordings_dir().string()},
                    tags),
               who));
    std::vector<std::string> plant{
        "plant_server", "--rig", e_.rig_path.string(), "--mode", mode_, "--trace-readers", "2"};
    if (e_.scenario_path) plant = with(plant, {"--scenario", e_.scenario_path->string()});
    start("plant_server", plant);
    for (std::size_t i = 0; i < e_.controller_paths.size(); ++i) {
      start(checked_.controller_ids[i],
            {"controller_node", "--config", e_.controller_paths[i].string(), "--rig",
             checked_.rig_name});
    }
  }

  void check_processes() const {
    for (const auto& p : processes_) {
      if (!p->running())
        throw RunFailure(p->name() + " exited (log " + p->log_path() + "):\n" + tail(p->log()));
    }
  }
  static std::string tail(const std::string& log) {
    std::size_t from = log.size();
    for (int lines = 0; from > 0 && lines < 8; --from) {
      if (log[from - 1] == '\n' && from != log.size()) ++lines;
    }
    return log.substr(from);
  }

  void check_alive(const SequenceStep& s) const {
    if (o_.interrupted && o_.interrupted->load()) throw RunFailure(at(s) + "interrupted");
    check_processes();
    const auto state = client_->state();
    if (!state) return;
    // A trip lands the object and may be over (IDLE, the trip latched) before this looks: a
    // latched trip, or an object that should float and does not, ends the run.
    const bool down = floating_ && state->state() != msg::SUPERVISOR_STATE_LEVITATING;
    if (state->latched_trips().empty() && !down && state->state() != msg::SUPERVISOR_STATE_ESTOP)
      return;
    std::string trips;
    for (const auto& t : state->latched_trips())
      trips += "\n  " + supervisor::trip_cause_name(t.cause()) + " (" + t.subject().to_string() +
               ") at tick " + std::to_string(t.plant_seq()) + ": " + t.detail().to_string();
    if (!trips.empty()) throw RunFailure(at(s) + "the rig tripped:" + trips);
    throw RunFailure(at(s) + "the object should float, the supervisor is " +
                     supervisor::state_name(state->state()));
  }

  supervisor::SupervisorClient::Reply request(const SequenceStep& s, std::uint32_t action,
                                              const std::string& argument = {}, double value = 0,
                                              const std::string& text = {}) {
    const auto reply = client_->request(action, argument, value, text, 5s);
    if (!reply.answered) throw RunFailure(at(s) + reply.text);
    if (!reply.accepted)
      throw RunFailure(at(s) + supervisor::request_name(action) + " rejected: " + reply.text);
    return reply;
  }

  void arm() {
    // Arming is refused until the plant and every controller are discovered and tracking; a
    // process that died meanwhile never will be.
    const auto deadline = Clock::now() + 60s;
    if (!client_->find(40s)) {
      check_processes();
      throw RunFailure("no supervisor found on " + client_->where() + " within 40 s");
    }
    std::string last;
    while (Clock::now() < deadline) {
      check_processes();
      if (o_.interrupted && o_.interrupted->load()) throw RunFailure("interrupted");
      const auto reply = client_->request(msg::REQUEST_ARM, {}, 0, {}, 5s);
      if (reply.accepted) {
        o_.say("armed: every controller computes in shadow");
        return;
      }
      last = reply.text;
      std::this_thread::sleep_for(200ms);
    }
    throw RunFailure("the rig could not be armed within 60 s: " + last);
  }

  /// Waits for the supervisor's state to satisfy `done`, checking trips and processes.
  template <class Predicate>
  void wait_state(const SequenceStep& s, double timeout_s, const std::string& what,
                  Predicate done) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(timeout_s));
    for (;;) {
      const auto state = client_->wait_state(Clock::now() + 100ms, done);
      if (state && done(*state)) return;
      check_alive(s);
      if (Clock::now() > deadline)
        throw RunFailure(
            at(s) + "timed out after " + seconds(timeout_s) + " waiting for " + what + " (state " +
            (state ? supervisor::state_name(state->state()) : std::string("unknown")) + ")");
    }
  }

  /// Waits until the plant reaches tick `target`; a plant that publishes no tick for 20 s of
  /// wall time has stopped, whatever the mode.
  void wait_tick(const SequenceStep& s, std::uint64_t target) {
    while (ticks_->last_seq() < target) {
      check_alive(s);
      if (Clock::now() - ticks_->last_arrival() > 20s)
        throw RunFailure(at(s) + "the plant published no tick for 20 s (at tick " +
                         std::to_string(ticks_->last_seq()) + ", waiting for " +
                         std::to_string(target) + ")");
      std::this_thread::sleep_for(5ms);
    }
  }

  void run_step(const SequenceStep& s) {
    using K = SequenceStep::Kind;
    std::uint64_t seq = 0;
    switch (s.kind) {
      case K::kLevitate: {
        seq = request(s, msg::REQUEST_LEVITATE).plant_seq;
        wait_state(s, s.timeout_s, "LEVITATING", [](const msg::SupervisorState& st) {
          return st.state() == msg::SUPERVISOR_STATE_LEVITATING;
        });
        floating_ = true;
        o_.say("levitating (requested at tick " + std::to_string(seq) + ")");
        break;
      }
      case K::kLand: {
        seq = request(s, msg::REQUEST_LAND).plant_seq;
        floating_ = false;  // landing now, by request
        wait_state(s, s.timeout_s, "the touchdown", [](const msg::SupervisorState& st) {
          return st.state() == msg::SUPERVISOR_STATE_IDLE ||
                 st.state() == msg::SUPERVISOR_STATE_ARMED;
        });
        o_.say("landed");
        break;
      }
      case K::kStep:
        seq = request(s, msg::REQUEST_STEP, {}, s.offset_m).plant_seq;
        o_.say("reference step to operating gap " + std::string(s.offset_m >= 0 ? "+" : "") +
               config::format_number(s.offset_m * 1e3) + " mm at tick " + std::to_string(seq));
        break;
      case K::kActivate:
        seq = request(s, msg::REQUEST_ACTIVATE, s.controller).plant_seq;
        o_.say("switched to " + s.controller + " at tick " + std::to_string(seq));
        break;
      case K::kNote:
        seq = request(s, msg::REQUEST_NOTE, {}, 0, s.text).plant_seq;
        break;
      case K::kHold: {
        wait_tick(s, 0);
        const auto target =
            s.until_plant_s
                ? static_cast<std::uint64_t>(std::llround(*s.until_plant_s / ts()))
                : ticks_->last_seq() + static_cast<std::uint64_t>(std::llround(s.for_s / ts()));
        wait_tick(s, target);
        seq = ticks_->last_seq();
        break;
      }
      case K::kSettle: {
        ticks_->set_band(s.band_m);
        const auto needed = static_cast<std::uint64_t>(std::llround(s.for_s / ts()));
        const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(s.timeout_s));
        while (ticks_->ticks_in_band() < needed) {
          check_alive(s);
          if (Clock::now() > deadline)
            throw RunFailure(at(s) + "not settled within " + seconds(s.timeout_s) +
                             ": every channel within " + config::format_number(s.band_m) +
                             " m of its reference for " + seconds(s.for_s));
          std::this_thread::sleep_for(5ms);
        }
        seq = ticks_->last_seq();
        o_.say("settled at tick " + std::to_string(seq));
        break;
      }
    }
    if (!s.label.empty()) label_seq_[s.label] = seq;
  }

  void land_if_floating() {
    if (!client_ || !floating_) return;
    o_.say("landing");
    const auto reply = client_->request(msg::REQUEST_LAND, {}, 0, {}, 5s);
    if (!reply.accepted) return;  // a trip lands the object itself
    client_->wait_state(Clock::now() + 15s, [](const msg::SupervisorState& st) {
      return st.state() != msg::SUPERVISOR_STATE_LANDING &&
             st.state() != msg::SUPERVISOR_STATE_LEVITATING;
    });
  }

  void stop(const std::vector<ChildProcess*>& group) {
    for (auto* p : group) p->signal(SIGINT);
    for (auto* p : group) {
      if (p->wait(10.0) < 0) {
        o_.say(p->name() + " did not stop within 10 s of SIGINT: killed");
        p->signal(SIGKILL);
        p->wait(5.0);
      }
    }
  }

  void stop_rig() {
    if (processes_.empty()) return;
    std::vector<ChildProcess*> rig, recorder;
    for (auto& p : processes_) (p->name() == "recorder" ? recorder : rig).push_back(p.get());
    // Controllers, plant and supervisor together (each stops cleanly on SIGINT; the supervisor
    // waits for the trace after its stop), then the recorder, so the file closes last.
    stop(rig);
    stop(recorder);
    processes_.clear();
  }

  std::filesystem::path find_recording() const {
    std::filesystem::path newest;
    std::filesystem::file_time_type newest_time{};
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(recordings_dir(), ec)) {
      if (entry.path().extension() != ".mcap") continue;
      if (newest.empty() || entry.last_write_time() > newest_time) {
        newest = entry.path();
        newest_time = entry.last_write_time();
      }
    }
    if (newest.empty() && !recorded_path_.empty() && std::filesystem::exists(recorded_path_))
      newest = recorded_path_;  // attached: the rig's own recorder wrote it
    return newest;
  }

  const ExperimentFile& e_;
  const CheckedExperiment& checked_;
  const RunOptions& o_;
  std::string mode_;
  std::vector<std::unique_ptr<ChildProcess>> processes_;
  std::unique_ptr<transport::Participant> participant_;
  std::unique_ptr<supervisor::SupervisorClient> client_;
  std::unique_ptr<TickWatch> ticks_;
  std::map<std::string, std::uint64_t> label_seq_;
  bool floating_ = false;
  std::string recorded_path_;
};

}  // namespace

RunResult run_experiment(const ExperimentFile& experiment, const CheckedExperiment& checked,
                         const RunOptions& options) {
  return Run(experiment, checked, options).go();
}

}  // namespace maglev::experiment
