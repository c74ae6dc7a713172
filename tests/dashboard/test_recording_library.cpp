// The gateway's recordings for review (recording_library.h) against real MCAP files, written by
// the supervisor's own Recorder: a ball levitating at 10 kHz with a reference step (the gap a
// first-order lag), a one-tick voltage spike, a controller switch, a note and a trip. The list,
// the metadata with step metrics, decimated series, compare and the refusals of bad requests.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "dashboard/gateway/frame_codec.h"
#include "dashboard/gateway/live_feed.h"
#include "dashboard/gateway/recording_library.h"
#include "supervisor/recorder.h"
#include "tools/review/step_metrics.h"

namespace maglev::dashboard {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::int64_t kTsNs = 100'000;  // 10 kHz
constexpr std::uint64_t kFirstSeq = 1000;
constexpr std::size_t kTicks = 10'000;  // 1 s
constexpr std::size_t kStepTick = 3000, kSpikeTick = 6543, kSwitchTick = 8000;
constexpr double kFrom_m = 1.6e-3, kTo_m = 2.1e-3;
constexpr double kSpike_v = 30.0;  // the rest of the run stays below 14.1 V
constexpr std::int64_t kWall2024_ns = 1'704'067'200'000'000'000;

/// Plant time of tick `seq` exactly as the reader computes it from PlantSample.t_ns.
double t_of(std::uint64_t seq) { return static_cast<double>(seq * kTsNs) * 1e-9; }

/// The run as written, tick by tick (index i: seq kFirstSeq + i).
struct KnownRun {
  std::vector<double> t_s, gap_m, reference_m, current_a, voltage_v;
};

KnownRun known_run(double tau_s) {
  KnownRun r;
  for (std::size_t i = 0; i < kTicks; ++i) {
    const double t = t_of(kFirstSeq + i);
    const bool stepped = i >= kStepTick;
    const double ref = stepped ? kTo_m : kFrom_m;
    const double gap =
        stepped ? kTo_m + (kFrom_m - kTo_m) * std::exp(-(t - t_of(kFirstSeq + kStepTick)) / tau_s)
                : kFrom_m;
    r.t_s.push_back(t);
    r.gap_m.push_back(gap);
    r.reference_m.push_back(ref);
    r.current_a.push_back(1.0 + 200.0 * (ref - gap));
    r.voltage_v.push_back(i == kSpikeTick ? kSpike_v : 12.0 + 4000.0 * (ref - gap));
  }
  return r;
}

msg::SupervisorEvent event(std::uint64_t n, std::uint64_t plant_seq, std::uint32_t kind,
                           const std::string& text, std::uint32_t cause = 0) {
  msg::SupervisorEvent e;
  e.event_seq(n);
  e.plant_seq(plant_seq);
  e.wall_ns(kWall2024_ns + static_cast<std::int64_t>(n));
  e.kind(kind);
  e.trip_cause(cause);
  e.subject(kind == msg::EVENT_NOTE ? "gateway@lab/1" : "supervisor");
  e.text(text);
  return e;
}

/// Records `run` to `path` with the real Recorder, its first message at wall time `wall0_ns`.
void record(const fs::path& path, const KnownRun& run, std::int64_t wall0_ns) {
  supervisor::RecorderOptions o;
  o.directory = path.parent_path().string();
  o.software_version = "test";
  supervisor::Recorder recorder(o);
  recorder.start(path.string());
  msg::PlantInfo info;
  info.rig("ball");
  info.model("ball");
  info.mode("lockstep");
  info.channel_count(1);
  info.sample_period_s(1e-4);
  info.channel_names().push_back("ball");
  recorder.record_plant_info(info, wall0_ns, wall0_ns);
  for (const char* id : {"pd", "servo"}) {
    msg::ControllerStatus s;
    s.controller_id(id);
    s.controller_key(transport::controller_key(id));
    recorder.record<msg::ControllerStatusPubSubType>(supervisor::RecordedTopic::kControllerStatus,
                                                     s, wall0_ns, wall0_ns);
  }
  const auto pd = transport::controller_key("pd"), servo = transport::controller_key("servo");
  for (std::size_t first = 0; first < kTicks; first += 100) {
    msg::PlantTrace trace;
    trace.first_seq(kFirstSeq + first);
    trace.samples().resize(100);
    for (std::size_t j = 0; j < 100; ++j) {
      const std::size_t i = first + j;
      auto& s = trace.samples()[j];
      s.seq(kFirstSeq + i);
      s.t_ns(static_cast<std::int64_t>((kFirstSeq + i) * kTsNs));
      s.channel_count(1);
      s.gap_m()[0] = run.gap_m[i];
      s.reference_m()[0] = run.reference_m[i];
      s.coil_current_a()[0] = run.current_a[i];
      s.applied_voltage_v()[0] = run.voltage_v[i];
      s.active_controller_key(i < kSwitchTick ? pd : servo);
      s.plant_mode(msg::PLANT_MODE_LEVITATE);
    }
    const std::int64_t log = wall0_ns + static_cast<std::int64_t>(first) * kTsNs;
    recorder.record_plant_trace(trace, log, log);
  }
  const std::vector<msg::SupervisorEvent> events{
      event(1, kFirstSeq, msg::EVENT_STATE_CHANGE, "ARMED -> LEVITATING (levitate)"),
      event(2, kFirstSeq + kSwitchTick, msg::EVENT_SWITCH, "switch to 'servo'"),
      event(3, kFirstSeq + 5000, msg::EVENT_NOTE, "spike expected"),
      event(4, kFirstSeq + kTicks - 10, msg::EVENT_TRIP, "gap out of band: 3 mm",
            msg::TRIP_GAP_OUT_OF_BAND)};
  for (const auto& e : events) {
    recorder.record<msg::SupervisorEventPubSubType>(supervisor::RecordedTopic::kSupervisorEvent, e,
                                                    wall0_ns + 1'000'000'000, wall0_ns);
  }
  recorder.stop();
}

class Library : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::path(MAGLEV_TEST_TMP) / ("recordings-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    record(dir_ / "ball-old.mcap", known_run(0.02), kWall2024_ns);
    record(dir_ / "ball-new.mcap", known_run(0.02), kWall2024_ns + 3600'000'000'000);
    record(dir_ / "ball-slow.mcap", known_run(0.03), kWall2024_ns + 60'000'000'000);
    std::ofstream(dir_ / "broken.mcap") << "not a recording\n";
    std::ofstream(dir_ / "empty.mcap").close();
    std::ofstream(dir_ / "supervisor.log") << "not listed\n";
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static json get_json(RecordingLibrary& lib, const std::string& target) {
    const LibraryReply r = lib.handle(target);
    EXPECT_EQ(r.status, 200) << target << ": " << r.body;
    EXPECT_EQ(r.content_type, "application/json");
    return json::parse(r.body);
  }
  static PlotFrame get_frame(RecordingLibrary& lib, const std::string& target,
                             std::size_t& signals) {
    const LibraryReply r = lib.handle(target);
    EXPECT_EQ(r.status, 200) << target << ": " << r.body;
    EXPECT_EQ(r.content_type, "application/octet-stream");
    const std::vector<std::uint8_t> bytes(r.body.begin(), r.body.end());
    return decode_plot_frame(bytes, signals);
  }

  static fs::path dir_;
};
fs::path Library::dir_;

TEST_F(Library, ListsTheRecordingsNewestFirstAndUnreadableFilesWithTheirError) {
  RecordingLibrary lib(dir_);
  const json list = get_json(lib, "/api/recordings?token=whatever");
  EXPECT_EQ(list["dir"], dir_.string());
  EXPECT_TRUE(list["exists"]);
  const json& rows = list["recordings"];
  ASSERT_EQ(rows.size(), 5u) << list.dump(2);  // the .log is not a recording
  std::vector<std::string> readable;
  for (const auto& row : rows) {
    if (row.contains("error")) {
      EXPECT_FALSE(row.contains("rig")) << row.dump();
      EXPECT_TRUE(row["name"] == "broken.mcap" || row["name"] == "empty.mcap") << row.dump();
      continue;
    }
    readable.push_back(row["name"]);
  }
  EXPECT_EQ(readable,
            (std::vector<std::string>{"ball-new.mcap", "ball-slow.mcap", "ball-old.mcap"}));
  const json& newest = *std::find_if(rows.begin(), rows.end(),
                                     [](const json& r) { return r["name"] == "ball-new.mcap"; });
  EXPECT_EQ(newest["rig"], "ball");
  EXPECT_EQ(newest["clock_mode"], "lockstep");
  EXPECT_EQ(newest["scenario"], "");
  EXPECT_EQ(newest["ticks"], kTicks);
  EXPECT_NEAR(newest["duration_s"].get<double>(), (kTicks - 1) * 1e-4, 1e-9);
  EXPECT_EQ(newest["controllers"], (json{"pd", "servo"}));
  EXPECT_EQ(newest["trips"], (json{"gap out of band: 3 mm"}));
  EXPECT_EQ(newest["recovered"], false);
  EXPECT_EQ(newest["bytes"], fs::file_size(dir_ / "ball-new.mcap"));
  EXPECT_GT(newest["start_wall_ns"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(newest["step_count"], 1);
  EXPECT_EQ(newest["switch_count"], 1);
  // Listing again reads nothing: every entry is kept for its file's version.
  const auto loads = lib.loads();
  get_json(lib, "/api/recordings");
  EXPECT_EQ(lib.loads(), loads);
}

TEST_F(Library, TheSeriesKeepsTheOneTickSpikeInExactlyOneBucket) {
  RecordingLibrary lib(dir_);
  std::size_t signals = 0;
  const PlotFrame whole = get_frame(lib, "/api/recordings/ball-new.mcap/series?width=100", signals);
  ASSERT_EQ(signals, 4u);  // gap, reference, current, voltage of the one channel
  ASSERT_EQ(whole.buckets.size(), 100u);
  EXPECT_EQ(whole.first_tick, kFirstSeq);
  EXPECT_EQ(whole.last_tick, kFirstSeq + kTicks - 1);
  const double spike_t = t_of(kFirstSeq + kSpikeTick);
  auto spikes = [&](const PlotFrame& f, double bucket_s) {
    int n = 0;
    for (const auto& b : f.buckets) {
      if (b.max[3] == static_cast<float>(kSpike_v)) {
        ++n;
        EXPECT_LE(b.t0_s, spike_t);
        EXPECT_GT(b.t0_s + bucket_s, spike_t);
      } else {
        EXPECT_LT(b.max[3], 14.1f);
      }
    }
    return n;
  };
  const double run_s = t_of(kFirstSeq + kTicks - 1) - t_of(kFirstSeq);
  EXPECT_EQ(spikes(whole, run_s / 100), 1);
  // A window around it, an odd width: still in one bucket.
  const PlotFrame zoom =
      get_frame(lib,
                "/api/recordings/ball-new.mcap/series?t0=" + std::to_string(spike_t - 0.05) +
                    "&t1=" + std::to_string(spike_t + 0.05) + "&width=7",
                signals);
  EXPECT_EQ(zoom.buckets.size(), 7u);
  EXPECT_EQ(spikes(zoom, 0.1 / 7), 1);
}

TEST_F(Library, EveryTickOfTheWindowIsInExactlyOneBucket) {
  RecordingLibrary lib(dir_);
  const KnownRun run = known_run(0.02);
  // Both ends on a tick, as the reader computes its time: those ticks are in.
  const double t0 = t_of(kFirstSeq + 3000), t1 = t_of(kFirstSeq + 5432);
  const SeriesWindow w = lib.series("ball-new.mcap", t0, t1, 37);
  const auto in_window = static_cast<std::uint64_t>(
      std::count_if(run.t_s.begin(), run.t_s.end(), [&](double t) { return t >= t0 && t <= t1; }));
  EXPECT_EQ(w.ticks, in_window);
  ASSERT_EQ(w.buckets.size(), 37u);
  std::uint64_t counted = 0;
  for (std::size_t i = 0; i < w.buckets.size(); ++i) {
    const Bucket& b = w.buckets[i];
    counted += b.last_seq - b.first_seq + 1;
    if (i > 0) {
      EXPECT_EQ(b.first_seq, w.buckets[i - 1].last_seq + 1) << "bucket " << i;
    }
    EXPECT_NEAR(b.t0_s, t0 + static_cast<double>(i) * (t1 - t0) / 37, 1e-12);
  }
  EXPECT_EQ(counted, in_window);
  EXPECT_EQ(w.buckets.front().first_seq, kFirstSeq + 3000);
  EXPECT_EQ(w.buckets.back().last_seq, kFirstSeq + 5432);
  // The defaults: the whole run.
  const SeriesWindow all = lib.series("ball-new.mcap", std::nullopt, std::nullopt, 1000);
  EXPECT_EQ(all.ticks, kTicks);
  EXPECT_EQ(all.buckets.size(), 1000u);
  EXPECT_EQ(all.signals, LiveFeed::signal_names(1));
}

TEST_F(Library, TheWidthIsClampedAndAZoomedInWindowHasOneBucketPerTick) {
  RecordingLibrary lib(dir_);
  std::size_t signals = 0;
  const PlotFrame one = get_frame(lib, "/api/recordings/ball-new.mcap/series?width=0", signals);
  ASSERT_EQ(one.buckets.size(), 1u);
  EXPECT_EQ(one.buckets[0].max[3], static_cast<float>(kSpike_v));
  EXPECT_EQ(one.buckets[0].min[0], static_cast<float>(kFrom_m));
  EXPECT_EQ(get_frame(lib, "/api/recordings/ball-new.mcap/series?width=-3", signals).buckets.size(),
            1u);
  EXPECT_EQ(
      get_frame(lib, "/api/recordings/ball-new.mcap/series?width=100000", signals).buckets.size(),
      4000u);
  // 5 ms of 10 kHz over 1000 px: 51 ticks, each a bucket of its own, at most `width` buckets.
  const SeriesWindow w =
      lib.series("ball-new.mcap", t_of(kFirstSeq + 2000), t_of(kFirstSeq + 2050), 1000);
  EXPECT_EQ(w.ticks, 51u);
  EXPECT_EQ(w.buckets.size(), 51u);
  for (const auto& b : w.buckets) EXPECT_EQ(b.first_seq, b.last_seq);
}

TEST_F(Library, TheMetadataHasTheStepMetricsOfStepMetricsAndTheEventsInPlantTime) {
  RecordingLibrary lib(dir_);
  const json m = get_json(lib, "/api/recordings/ball-new.mcap");
  EXPECT_EQ(m["name"], "ball-new.mcap");
  EXPECT_EQ(m["channels"], 1);
  EXPECT_EQ(m["channel_names"], (json{"ball"}));
  EXPECT_EQ(m["signals"], json(LiveFeed::signal_names(1)));
  EXPECT_DOUBLE_EQ(m["sample_period_s"].get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(m["t0_s"].get<double>(), t_of(kFirstSeq));
  EXPECT_DOUBLE_EQ(m["t1_s"].get<double>(), t_of(kFirstSeq + kTicks - 1));
  EXPECT_EQ(m["first_seq"], kFirstSeq);
  EXPECT_EQ(m["last_seq"], kFirstSeq + kTicks - 1);
  ASSERT_EQ(m["steps"].size(), 1u) << m["steps"].dump();
  const json& step = m["steps"][0];
  // analyse_step itself on the signal as written, from the step to the end of the run.
  const KnownRun run = known_run(0.02);
  const std::span<const double> t(run.t_s.data() + kStepTick, kTicks - kStepTick);
  const std::span<const double> y(run.gap_m.data() + kStepTick, kTicks - kStepTick);
  const review::StepMetrics direct = review::analyse_step(t, y, kFrom_m, kTo_m);
  EXPECT_EQ(step["seq"], kFirstSeq + kStepTick);
  EXPECT_DOUBLE_EQ(step["t_s"].get<double>(), t_of(kFirstSeq + kStepTick));
  EXPECT_EQ(step["settled"], direct.settled);
  EXPECT_DOUBLE_EQ(step["settling_time_s"].get<double>(), direct.settling_time_s);
  EXPECT_DOUBLE_EQ(step["overshoot_fraction"].get<double>(), direct.overshoot_fraction);
  EXPECT_DOUBLE_EQ(step["rise_time_s"].get<double>(), direct.rise_time_s);
  EXPECT_DOUBLE_EQ(step["steady_state_error_m"].get<double>(), direct.steady_state_error);
  EXPECT_NEAR(direct.settling_time_s, 0.02 * std::log(50.0), 2e-4);  // a first-order lag's
  EXPECT_EQ(step["controller"], "pd");

  ASSERT_EQ(m["switches"].size(), 1u);
  EXPECT_EQ(m["switches"][0]["seq"], kFirstSeq + kSwitchTick);
  EXPECT_EQ(m["switches"][0]["to"], "servo");
  std::map<std::string, json> by_kind;
  for (const auto& e : m["events"]) by_kind[e["kind_name"]] = e;
  ASSERT_EQ(by_kind.size(), 4u) << m["events"].dump(2);
  EXPECT_DOUBLE_EQ(by_kind["state_change"]["t_s"].get<double>(), t_of(kFirstSeq));
  EXPECT_DOUBLE_EQ(by_kind["switch"]["t_s"].get<double>(), t_of(kFirstSeq + kSwitchTick));
  EXPECT_EQ(by_kind["note"]["text"], "spike expected");
  EXPECT_EQ(by_kind["note"]["subject"], "gateway@lab/1");
  const json& trip = by_kind["trip"];
  EXPECT_EQ(trip["trip_cause"], msg::TRIP_GAP_OUT_OF_BAND);
  EXPECT_EQ(trip["trip_cause_name"], "gap out of band");
  EXPECT_DOUBLE_EQ(trip["t_s"].get<double>(), t_of(kFirstSeq + kTicks - 10));
}

TEST_F(Library, BadRequestsAreRefusedSayingWhatIsWrong) {
  RecordingLibrary lib(dir_);
  auto refused = [&](const std::string& target, int status, const std::string& says) {
    const LibraryReply r = lib.handle(target);
    EXPECT_EQ(r.status, status) << target << ": " << r.body;
    EXPECT_NE(r.body.find(says), std::string::npos) << target << ": " << r.body;
    EXPECT_EQ(r.content_type.rfind("text/plain", 0), 0u) << target;
  };
  const std::string series = "/api/recordings/ball-new.mcap/series";
  refused("/api/recordings/absent.mcap", 404, "no recording 'absent.mcap'");
  refused("/api/recordings/supervisor.log", 404, "no recording");
  refused("/api/recordings/..", 400, "bad recording name");
  refused("/api/recordings/..%2F..%2Fetc%2Fpasswd", 400, "without '/' or '..'");
  refused("/api/recordings/sub%2Fball.mcap/series", 400, "bad recording name");
  refused("/api/recordings/ball%zz.mcap", 400, "malformed %-escape");
  refused(series + "?t0=abc", 400, "t0: 'abc' is not a number");
  refused(series + "?t0=0&t1=nan", 400, "t1: 'nan' is not a number");
  refused(series + "?t1=1e999", 400, "t1:");
  refused(series + "?t0=", 400, "t0:");
  refused(series + "?width=ten", 400, "width: 'ten' is not a whole number");
  refused(series + "?t0=0.5&t1=0.2", 400, "must be less than t1");
  refused("/api/recordings/ball-new.mcap/nothing", 404, "no such endpoint");
  refused("/api/recordings/broken.mcap", 422, "not an MCAP file");
  refused("/api/recordings/broken.mcap/series", 422, "not an MCAP file");
  refused("/api/recordings/empty.mcap", 422, "an empty file");
  refused("/api/compare?a=ball-new.mcap", 400, "b: missing");
  refused("/api/compare?a=ball-new.mcap&b=ball-old.mcap&align=middle", 400, "align: 'middle'");
  refused("/api/compare?a=ball-new.mcap&b=broken.mcap", 422, "not an MCAP file");
  refused("/api/compare?a=ball-new.mcap&b=ball-old.mcap&width=x", 400, "width:");
  refused("/api/compare?a=ball-new.mcap&b=ball-old.mcap&pre=-1", 400, "pre");
  // Aligned on another event both runs have.
  EXPECT_EQ(lib.handle("/api/compare?a=ball-new.mcap&b=ball-old.mcap&align=trip").status, 200);
  // A missing directory lists nothing rather than failing: the supervisor makes it later.
  RecordingLibrary none(dir_ / "not-yet");
  const json empty = get_json(none, "/api/recordings");
  EXPECT_FALSE(empty["exists"]);
  EXPECT_TRUE(empty["recordings"].empty());
}

TEST_F(Library, ARunComparedWithItselfAgreesAndASlowerOneDoesNot) {
  RecordingLibrary lib(dir_);
  const json same =
      get_json(lib, "/api/compare?a=ball-new.mcap&b=ball-new.mcap&align=step&width=200");
  EXPECT_TRUE(same["agree"]) << same.dump(2);
  ASSERT_EQ(same["runs"].size(), 2u);
  ASSERT_EQ(same["against_baseline"].size(), 1u);
  for (const auto& s : same["against_baseline"][0]["signals"]) {
    EXPECT_TRUE(s["pass"]) << s.dump();
    EXPECT_EQ(s["max_abs_diff"], 0.0) << s.dump();
  }
  // Aligned on the step, from it to the end: 0.7 s of the run, zero at the step.
  EXPECT_EQ(same["window_s"][0], 0.0);
  EXPECT_NEAR(same["window_s"][1].get<double>(), (kTicks - 1 - kStepTick) * 1e-4, 1e-9);
  const json& sa = same["runs"][0]["series"];
  const json& sb = same["runs"][1]["series"];
  EXPECT_EQ(same["runs"][0]["name"], "ball-new.mcap");
  ASSERT_EQ(sa["t_s"].size(), 200u);
  EXPECT_EQ(sa["t_s"][0], 0.0);
  EXPECT_EQ(sa, sb);
  for (const char* name :
       {"gap_m[0]", "reference_m[0]", "coil_current_a[0]", "applied_voltage_v[0]"}) {
    ASSERT_TRUE(sa["signals"].contains(name)) << name;
    EXPECT_EQ(sa["signals"][name]["min"].size(), 200u);
    EXPECT_EQ(sa["signals"][name]["last"].size(), 200u);
  }
  EXPECT_EQ(sa["signals"]["reference_m[0]"]["max"][0], kTo_m) << "the shortest float text";
  const auto spike = std::count(sa["signals"]["applied_voltage_v[0]"]["max"].begin(),
                                sa["signals"]["applied_voltage_v[0]"]["max"].end(), json(kSpike_v));
  EXPECT_EQ(spike, 1);
  EXPECT_DOUBLE_EQ(same["runs"][0]["settling_time_s"].get<double>(),
                   same["runs"][1]["settling_time_s"].get<double>());

  const json slower = get_json(lib, "/api/compare?a=ball-new.mcap&b=ball-slow.mcap");
  EXPECT_FALSE(slower["agree"]);
  EXPECT_NE(slower["runs"][0]["series"]["signals"]["gap_m[0]"],
            slower["runs"][1]["series"]["signals"]["gap_m[0]"]);
  EXPECT_EQ(slower["width"], RecordingLibrary::kDefaultWidth);
}

TEST_F(Library, DecodedRunsAreCachedAndAChangedFileIsReadAgain) {
  const fs::path path = dir_ / "ball-changing.mcap";
  record(path, known_run(0.02), kWall2024_ns);
  RecordingLibrary lib(dir_, /*cache_size=*/2);
  lib.series("ball-changing.mcap", std::nullopt, std::nullopt, 100);
  lib.series("ball-changing.mcap", 0.2, 0.3, 10);
  lib.metadata_json("ball-changing.mcap");
  EXPECT_EQ(lib.loads(), 1u) << "zooming re-read the file";
  // Another run in its place: another mtime (and size), read anew.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  record(path, known_run(0.03), kWall2024_ns);
  const json m = json::parse(lib.metadata_json("ball-changing.mcap"));
  EXPECT_EQ(lib.loads(), 2u);
  EXPECT_NEAR(m["steps"][0]["settling_time_s"].get<double>(), 0.03 * std::log(50.0), 2e-4);
  // Two others push it out of a cache of two.
  lib.series("ball-new.mcap", std::nullopt, std::nullopt, 10);
  lib.series("ball-old.mcap", std::nullopt, std::nullopt, 10);
  lib.series("ball-changing.mcap", std::nullopt, std::nullopt, 10);
  EXPECT_EQ(lib.loads(), 5u);
  // A fresh gateway's list decodes every file once and keeps the newest while there is room:
  // the run a browser opens from the list is not read a second time.
  RecordingLibrary fresh(dir_);
  fresh.list_json();
  EXPECT_EQ(fresh.loads(), 6u);  // five .mcap files of the suite and this one
  fresh.metadata_json("ball-changing.mcap");
  fresh.series("ball-new.mcap", std::nullopt, std::nullopt, 10);
  EXPECT_EQ(fresh.loads(), 6u);
  fs::remove(path);
}

}  // namespace
}  // namespace maglev::dashboard
