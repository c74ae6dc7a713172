// A full disk under a levitating rig, for real: the recordings directory is a 4 MiB tmpfs
// (root only, as in CI), the processes are the real ones over DDS in lockstep. The recorder's
// write fails with ENOSPC; the supervisor must say so (event, latched error, `ctl status`) and,
// with recording_required, land the rig on a "recording failed" trip; without it the rig flies
// on. Either way what reached the disk is recoverable and complete up to where the disk filled.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "system_fixture.h"
#include "tools/review/recording.h"

namespace maglev::testing {
namespace {

namespace wire = transport::wire;
namespace fs = std::filesystem;

/// A small tmpfs mounted on a fresh directory, unmounted (lazily: the supervisor may still
/// hold the file) and removed when it goes.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(const char* size) {
    char dir[] = "/tmp/maglev-fulldisk-XXXXXX";
    if (mkdtemp(dir) == nullptr) return;
    dir_ = dir;
    const std::string options = std::string("size=") + size;
    mounted_ = ::mount("tmpfs", dir, "tmpfs", 0, options.c_str()) == 0;
    if (!mounted_) mount_errno_ = errno;
  }
  ~SmallTmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ignored;
    if (!dir_.empty()) fs::remove_all(dir_, ignored);
  }
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
  bool mounted() const { return mounted_; }
  int mount_errno() const { return mount_errno_; }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
  int mount_errno_ = 0;
};

class FullDisk : public SystemTest {
 protected:
  /// Everything up and levitating, the supervisor recording onto the small tmpfs.
  void levitate_recording_to_tmpfs(bool recording_required) {
    if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root (CI runs as root)";
    if (disk_.mount_errno() == EPERM) {
      GTEST_SKIP() << "root without CAP_SYS_ADMIN (a container?): cannot mount a tmpfs";
    }
    ASSERT_TRUE(disk_.mounted()) << "mount tmpfs on " << disk_.dir()
                                 << " failed: " << std::strerror(disk_.mount_errno());
    const fs::path config = work_dir_ / "supervisor.yaml";
    {
      std::ifstream in(source_file("config/supervisor/ball.yaml"));
      std::ofstream out(config);
      std::string line;
      while (std::getline(in, line)) {
        if (line.rfind("recordings_dir:", 0) == 0) {
          line = "recordings_dir: " + disk_.dir().string();
        } else if (line.rfind("recording_required:", 0) == 0) {
          line = std::string("recording_required: ") + (recording_required ? "true" : "false");
        }
        out << line << "\n";
      }
    }
    supervisor_config_ = config.string();
    start_supervisor();
    ASSERT_TRUE(wait_until([&] { return observer_->state().heartbeat() > 0; }, 20));
    start_plant();
    start_controller("servo", "config/controllers/ball_servo.yaml");
    start_controller("pd", "config/controllers/ball_pd.yaml");
    arm();
    ASSERT_EQ(ctl({"levitate"}).exit_code, 0);
    levitated_at_ = wait_for_levitation(30);
  }

  /// Waits for the failure's event and returns it.
  wire::SupervisorEvent wait_for_failure_event() {
    wire::SupervisorEvent failure;
    EXPECT_TRUE(wait_until(
        [&] {
          for (const auto& e : observer_->events()) {
            if (e.kind() == wire::EVENT_RECORDING_FAILED) {
              failure = e;
              return true;
            }
          }
          return false;
        },
        120))
        << "the disk never filled, or nobody said so";
    return failure;
  }

  /// The file on the tmpfs, recovered elsewhere, holds every seq from the first without a gap.
  void expect_recoverable_up_to_the_failure() {
    fs::path crashed;
    for (const auto& entry : fs::directory_iterator(disk_.dir())) {
      if (entry.path().extension() == ".mcap") crashed = entry.path();
    }
    ASSERT_FALSE(crashed.empty());
    const fs::path recovered = work_dir_ / "recovered.mcap";
    const CommandResult r =
        run_command({binary("maglev-review"), "recover", crashed.string(), recovered.string()},
                    work_dir_.string(), 120);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const review::Recording rec = review::load_recording(recovered.string());
    ASSERT_GT(rec.plant.size(), 1000u);
    EXPECT_EQ(rec.seq_gaps, 0u);
    EXPECT_EQ(rec.plant.size(), rec.plant.seq.back() - rec.plant.seq.front() + 1);
    std::cout << "the 4 MiB disk held plant seqs " << rec.plant.seq.front() << " to "
              << rec.plant.seq.back() << " (" << rec.plant.size() << " samples)\n";
  }

  SmallTmpfs disk_{"4m"};  // ~1.5 s of every tick as messages: full while levitating
  std::uint64_t levitated_at_ = 0;
};

bool has_trip(const wire::SupervisorState& s, std::uint32_t cause, const std::string& subject) {
  for (const auto& t : s.latched_trips()) {
    if (t.cause() == cause && t.subject() == subject) return true;
  }
  return false;
}

TEST_F(FullDisk, WithRecordingRequiredTheSupervisorTripsNamingTheRecorderAndLands) {
  levitate_recording_to_tmpfs(true);
  if (IsSkipped() || HasFatalFailure()) return;
  const wire::SupervisorEvent failure = wait_for_failure_event();
  EXPECT_EQ(failure.subject(), "recorder");
  EXPECT_NE(failure.text().to_string().find("No space left on device"), std::string::npos)
      << failure.text().to_string();
  ASSERT_TRUE(wait_until(
      [&] { return has_trip(observer_->state(), wire::TRIP_RECORDING_FAILED, "recorder"); }, 20))
      << "no latched 'recording failed' trip";
  EXPECT_NE(observer_->state().recording_error().to_string().find("No space left on device"),
            std::string::npos);
  EXPECT_EQ(observer_->state().recording_path().size(), 0u);
  ASSERT_EQ(ctl({"wait", "idle", "--timeout", "60"}, 70).exit_code, 0) << "never landed";
  const auto ticks = observer_->ticks();
  ASSERT_FALSE(ticks.empty());
  EXPECT_EQ(ticks.back().plant_mode, wire::PLANT_MODE_OFF);
  EXPECT_TRUE(ticks.back().flags & wire::SAMPLE_FLAG_LANDED);
  EXPECT_TRUE(processes_.at("plant_server")->running());

  const CommandResult status = ctl({"status"});
  EXPECT_NE(status.output.find("recording FAILED"), std::string::npos) << status.output;
  // No new flight until a recording runs again.
  ASSERT_EQ(ctl({"reset"}).exit_code, 0);
  const CommandResult arm = ctl({"arm"});
  EXPECT_NE(arm.exit_code, 0);
  EXPECT_NE(arm.output.find("recording_required"), std::string::npos) << arm.output;
  expect_recoverable_up_to_the_failure();
}

TEST_F(FullDisk, WithoutRecordingRequiredTheRigFliesOnAndTheErrorIsLatched) {
  levitate_recording_to_tmpfs(false);
  if (IsSkipped() || HasFatalFailure()) return;
  const wire::SupervisorEvent failure = wait_for_failure_event();
  EXPECT_EQ(failure.subject(), "recorder");
  const std::uint64_t failed_at = observer_->last_seq();
  ASSERT_TRUE(wait_until([&] { return observer_->last_seq() >= failed_at + 10000; }, 120));
  for (const auto& t : observer_->ticks()) {
    if (t.seq > failed_at) {
      ASSERT_EQ(t.plant_mode, wire::PLANT_MODE_LEVITATE) << "at " << t.seq;
    }
  }
  EXPECT_TRUE(observer_->state().latched_trips().empty());
  EXPECT_EQ(observer_->state().state(), wire::SUPERVISOR_STATE_LEVITATING);
  EXPECT_NE(observer_->state().recording_error().to_string().find("No space left on device"),
            std::string::npos);
  const CommandResult status = ctl({"status"});
  EXPECT_NE(status.output.find("recording FAILED"), std::string::npos) << status.output;
  ASSERT_EQ(ctl({"land"}).exit_code, 0);
  ASSERT_EQ(ctl({"wait", "idle", "--timeout", "60"}, 70).exit_code, 0);
  expect_recoverable_up_to_the_failure();
}

}  // namespace
}  // namespace maglev::testing
