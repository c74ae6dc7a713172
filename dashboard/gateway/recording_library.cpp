#include "dashboard/gateway/recording_library.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <list>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <system_error>

#include "dashboard/gateway/frame_codec.h"
#include "dashboard/gateway/live_feed.h"
#include "supervisor/names.h"
#include "tools/review/compare.h"
#include "tools/review/recording.h"
#include "tools/review/summary.h"

namespace maglev::dashboard {

namespace fs = std::filesystem;
namespace wire = transport::wire;
using nlohmann::json;

namespace {

/// A file as it is now: another size or mtime is another version of it (a recording still being
/// written grows), to be read again.
struct FileKey {
  std::string path;
  std::int64_t mtime_unix_ns = 0;
  std::uintmax_t bytes = 0;
  bool operator==(const FileKey&) const = default;
};

std::optional<FileKey> key_of(const fs::path& p) {
  std::error_code ec;
  FileKey k;
  k.path = p.string();
  k.bytes = fs::file_size(p, ec);
  if (ec) return std::nullopt;
  const auto mtime = fs::last_write_time(p, ec);
  if (ec) return std::nullopt;
  k.mtime_unix_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::file_clock::to_sys(mtime).time_since_epoch())
                        .count();
  return k;
}

/// A parameter's text as quoted in an error: bounded, so a long query is not echoed whole.
std::string in_quotes(std::string_view text) {
  constexpr std::size_t kMax = 60;
  return "'" + std::string(text.substr(0, kMax)) + (text.size() > kMax ? "…'" : "'");
}

/// `text` with its %XX escapes (and, in a query, '+') decoded; throws 400 naming `what`.
std::string percent_decoded(std::string_view text, std::string_view what, bool query) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '+' && query) {
      out.push_back(' ');
    } else if (c != '%') {
      out.push_back(c);
    } else {
      unsigned value = 0;
      const char* first = text.data() + i + 1;
      if (i + 2 >= text.size() || std::from_chars(first, first + 2, value, 16).ptr != first + 2) {
        throw LibraryError(400, std::string(what) + ": a malformed %-escape in " + in_quotes(text));
      }
      out.push_back(static_cast<char>(value));
      i += 2;
    }
  }
  return out;
}

/// The query's parameters, decoded; the first of a repeated name counts.
std::map<std::string, std::string> parse_query(std::string_view query) {
  std::map<std::string, std::string> out;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const auto eq = pair.find('=');
    const std::string key = percent_decoded(pair.substr(0, eq), "query", true);
    const std::string value =
        eq == std::string_view::npos ? "" : percent_decoded(pair.substr(eq + 1), key, true);
    out.emplace(key, value);
    if (amp == std::string_view::npos) break;
    query = query.substr(amp + 1);
  }
  return out;
}

using Query = std::map<std::string, std::string>;

/// A finite number of seconds, if the parameter is given; 400 naming it otherwise.
std::optional<double> seconds_param(const Query& q, const std::string& name) {
  const auto it = q.find(name);
  if (it == q.end()) return std::nullopt;
  const std::string& text = it->second;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
      !std::isfinite(value)) {
    throw LibraryError(400, name + ": " + in_quotes(text) + " is not a number of seconds");
  }
  return value;
}

/// The plot's width in pixels, clamped to 1..kMaxWidth (a browser asks for what it has).
int width_param(const Query& q) {
  const auto it = q.find("width");
  if (it == q.end()) return RecordingLibrary::kDefaultWidth;
  const std::string& text = it->second;
  long long value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw LibraryError(400, "width: " + in_quotes(text) + " is not a whole number of pixels");
  }
  return static_cast<int>(std::clamp<long long>(value, 1, RecordingLibrary::kMaxWidth));
}

std::string required_param(const Query& q, const std::string& name, const char* meaning) {
  const auto it = q.find(name);
  if (it == q.end() || it->second.empty()) {
    throw LibraryError(400, name + ": missing (" + meaning + ")");
  }
  return it->second;
}

std::string iso_utc(std::uint64_t wall_ns) {
  if (wall_ns == 0) return "";
  const auto seconds = static_cast<std::time_t>(wall_ns / 1'000'000'000ULL);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

/// The supervisor's event kinds by name (EVENT_* in idl/maglev.idl), for the browser's list.
std::string event_kind_name(std::uint32_t kind) {
  static const char* const kNames[] = {
      "state_change",     "trip", "operator_action",  "switch",
      "request_rejected", "info", "recording_failed", "duplicate_controller",
      "refused_by_plant", "note"};
  static_assert(std::size(kNames) == wire::EVENT_NOTE + 1);
  return kind < std::size(kNames) ? kNames[kind] : "kind " + std::to_string(kind);
}

/// The sample period: the plant's own word, else what the trace shows, else 0.
double period_of(const review::Recording& r) {
  if (r.info && r.info->sample_period_s() > 0) return r.info->sample_period_s();
  const auto& p = r.plant;
  if (p.size() >= 2 && p.seq.back() > p.seq.front()) {
    return (p.t_s.back() - p.t_s.front()) / static_cast<double>(p.seq.back() - p.seq.front());
  }
  return 0.0;
}

/// Plant time of tick `seq`: the recorded tick's, or counted in sample periods from the nearest
/// recorded one (an event before the first traced tick or after the last); null without ticks.
json time_of_seq(const review::Recording& r, std::uint64_t seq) {
  const auto& p = r.plant;
  if (p.size() == 0) return nullptr;
  const auto at = std::lower_bound(p.seq.begin(), p.seq.end(), seq);
  std::size_t i = static_cast<std::size_t>(at - p.seq.begin());
  if (i < p.size() && p.seq[i] == seq) return p.t_s[i];
  if (i == p.size() || (i > 0 && p.seq[i] - seq > seq - p.seq[i - 1])) --i;
  return p.t_s[i] + (static_cast<double>(seq) - static_cast<double>(p.seq[i])) * period_of(r);
}

/// A float32 bucket value as the shortest decimal that reads back as it ("0.0016", not
/// "0.0015999999595806003"), null for a bucket without the signal.
json short_number(float v) {
  if (std::isnan(v)) return nullptr;
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  double d = 0.0;
  std::from_chars(text, end, d);
  return d;
}

json series_json(const SeriesWindow& w) {
  json t = json::array();
  for (const auto& b : w.buckets) t.push_back(b.t0_s);
  json signals = json::object();
  for (std::size_t s = 0; s < w.signals.size(); ++s) {
    json min = json::array(), max = json::array(), last = json::array();
    for (const auto& b : w.buckets) {
      min.push_back(short_number(b.min[s]));
      max.push_back(short_number(b.max[s]));
      last.push_back(short_number(b.last[s]));
    }
    signals[w.signals[s]] = {
        {"min", std::move(min)}, {"max", std::move(max)}, {"last", std::move(last)}};
  }
  return {{"t0_s", w.t0_s},   {"t1_s", w.t1_s},      {"bucket_s", w.bucket_s},
          {"ticks", w.ticks}, {"t_s", std::move(t)}, {"signals", std::move(signals)}};
}

/// The list's row of a readable recording (what `maglev-review list` shows, as JSON).
json entry_of(const std::string& name, const FileKey& key, const review::Recording& r,
              const review::Summary& s) {
  std::vector<std::string> controllers;
  for (const auto& [k, id] : r.controller_ids) controllers.push_back(id);
  std::sort(controllers.begin(), controllers.end());
  return {{"name", name},
          {"bytes", key.bytes},
          {"rig", s.rig},
          {"scenario", s.scenario},
          {"clock_mode", s.clock_mode},
          {"start_wall_ns", r.first_log_ns},
          {"start_utc", iso_utc(r.first_log_ns)},
          {"duration_s", s.duration_s},
          {"ticks", s.samples},
          {"controllers", controllers},
          {"trips", s.trips},
          {"notes", s.notes},
          {"operator", s.operator_name},
          {"step_count", s.steps.size()},
          {"switch_count", s.switches.size()},
          {"lost_samples", r.missing_samples + r.reported_dropped},
          {"recovered", r.recovered}};
}

json error_entry(const std::string& name, const FileKey& key, const std::string& error) {
  return {{"name", name}, {"bytes", key.bytes}, {"error", error}};
}

LibraryReply text_reply(int status, const std::string& text) {
  return {status, "text/plain; charset=utf-8", text + "\n"};
}

}  // namespace

SeriesWindow decimate_window(const review::PlantSeries& p, double t0_s, double t1_s, int width,
                             int channels, double t_zero_s) {
  SeriesWindow w;
  const int n = channels < 0 || channels > p.channel_count ? p.channel_count : channels;
  w.signals = LiveFeed::signal_names(static_cast<std::size_t>(n));
  w.t0_s = t0_s;
  w.t1_s = t1_s;
  w.width = std::max(width, 1);
  w.bucket_s = (t1_s - t0_s) / w.width;
  if (!(w.bucket_s > 0.0) || !std::isfinite(w.bucket_s)) return w;
  // The same comparison decides membership at both ends and inside, so no tick is in the
  // window by one test and out of it by another.
  const auto tau = [&](double t) { return t - t_zero_s; };
  const auto begin =
      std::partition_point(p.t_s.begin(), p.t_s.end(), [&](double t) { return tau(t) < t0_s; });
  const auto end =
      std::partition_point(begin, p.t_s.end(), [&](double t) { return tau(t) <= t1_s; });
  DisplayDecimator decimator(4 * static_cast<std::size_t>(n), w.bucket_s);
  // Times relative to t0_s, so bucket i is [i, i + 1) bucket widths; a tick at t1_s itself
  // would open bucket `width`, so it is put in the middle of the last one instead.
  const double last_bucket_s = (w.width - 0.5) * w.bucket_s;
  std::vector<float> values(4 * static_cast<std::size_t>(n));
  for (auto it = begin; it != end; ++it) {
    const auto i = static_cast<std::size_t>(it - p.t_s.begin());
    for (int c = 0; c < n; ++c) {
      float* v = values.data() + 4 * static_cast<std::size_t>(c);
      v[0] = static_cast<float>(p.gap(i, c));
      v[1] = static_cast<float>(p.reference(i, c));
      v[2] = static_cast<float>(p.current(i, c));
      v[3] = static_cast<float>(p.voltage(i, c));
    }
    decimator.add(p.seq[i], std::min(tau(*it) - t0_s, last_bucket_s), values.data());
  }
  w.ticks = static_cast<std::uint64_t>(end - begin);
  w.buckets = decimator.take(/*flush=*/true);
  for (auto& b : w.buckets) b.t0_s += t0_s;
  return w;
}

/// A decoded recording with what every endpoint derives from it.
struct RecordingLibrary::Loaded {
  std::string name;
  FileKey key;
  review::Recording recording;
  review::Summary summary;
  json entry;
};

struct RecordingLibrary::State {
  explicit State(std::size_t size) : cache_size(std::max<std::size_t>(size, 1)) {}

  /// The decoded run of exactly this version of the file, made the most recently used; an
  /// older version's is dropped (freed before the new one is read).
  std::shared_ptr<const Loaded> cached(const FileKey& key) {
    for (auto it = lru.begin(); it != lru.end(); ++it) {
      if ((*it)->key.path != key.path) continue;
      if ((*it)->key == key) {
        lru.splice(lru.begin(), lru, it);
        return lru.front();
      }
      lru.erase(it);
      break;
    }
    return nullptr;
  }
  /// Decodes the file; its list row is kept either way. 422 if it is no readable recording.
  std::shared_ptr<const Loaded> read(const std::string& name, const FileKey& key) {
    ++loads;
    auto loaded = std::make_shared<Loaded>();
    loaded->name = name;
    loaded->key = key;
    try {
      loaded->recording = review::load_recording(key.path);
    } catch (const std::exception& e) {  // NotARecording, or damaged beyond a scan
      entries[key.path] = {key, error_entry(name, key, e.what())};
      throw LibraryError(422, e.what());
    }
    // The reader grew its vectors by doubling: up to twice the ~60 bytes a tick, kept for as
    // long as the run is cached.
    review::PlantSeries& p = loaded->recording.plant;
    for (auto* v : {&p.t_s, &p.gap_m, &p.reference_m, &p.coil_current_a, &p.applied_voltage_v}) {
      v->shrink_to_fit();
    }
    for (auto* v : {&p.active_key, &p.plant_mode, &p.flags}) v->shrink_to_fit();
    p.seq.shrink_to_fit();
    loaded->summary = review::summarise(loaded->recording);
    loaded->entry = entry_of(name, key, loaded->recording, loaded->summary);
    entries[key.path] = {key, loaded->entry};
    return loaded;
  }

  std::mutex mutex;
  std::size_t cache_size;
  std::list<std::shared_ptr<const Loaded>> lru;  // most recently used first
  /// The list's rows by path, with the version of the file they were read from.
  std::map<std::string, std::pair<FileKey, json>> entries;
  std::uint64_t loads = 0;
};

RecordingLibrary::RecordingLibrary(fs::path dir, std::size_t cache_size)
    : dir_(std::move(dir)), state_(std::make_unique<State>(cache_size)) {}

RecordingLibrary::~RecordingLibrary() = default;

std::uint64_t RecordingLibrary::loads() const {
  std::lock_guard lock(state_->mutex);
  return state_->loads;
}

bool RecordingLibrary::serves(std::string_view path) {
  return path == "/api/recordings" || path.starts_with("/api/recordings/") ||
         path == "/api/compare";
}

fs::path RecordingLibrary::path_of(const std::string& name) const {
  const bool control = std::any_of(name.begin(), name.end(),
                                   [](char c) { return static_cast<unsigned char>(c) < 0x20; });
  if (name.empty() || name.find('/') != std::string::npos || name.find("..") != std::string::npos ||
      control) {
    throw LibraryError(400, "bad recording name " + in_quotes(name) +
                                ": a file name in the recordings directory, without '/' or '..'");
  }
  const fs::path path = dir_ / name;
  std::error_code ec;
  if (!name.ends_with(".mcap") || !fs::is_regular_file(path, ec)) {
    throw LibraryError(404, "no recording " + in_quotes(name) + " in " + dir_.string());
  }
  return path;
}

std::shared_ptr<const RecordingLibrary::Loaded> RecordingLibrary::load(const std::string& name) {
  State& st = *state_;
  const fs::path path = path_of(name);
  const auto key = key_of(path);
  if (!key) throw LibraryError(404, "no recording " + in_quotes(name) + " in " + dir_.string());
  if (auto hit = st.cached(*key)) return hit;
  // A version the list already found unreadable is not read again.
  if (const auto e = st.entries.find(key->path);
      e != st.entries.end() && e->second.first == *key && e->second.second.contains("error")) {
    throw LibraryError(422, e->second.second["error"].get<std::string>());
  }
  auto loaded = st.read(name, *key);
  st.lru.push_front(loaded);
  while (st.lru.size() > st.cache_size) st.lru.pop_back();
  return loaded;
}

std::string RecordingLibrary::list_json() {
  std::lock_guard lock(state_->mutex);
  State& st = *state_;
  json rows = json::array();
  std::error_code ec;
  const bool exists = fs::is_directory(dir_, ec);
  std::vector<std::pair<std::string, FileKey>> files;
  if (exists) {
    for (const auto& item : fs::directory_iterator(dir_, ec)) {
      std::error_code file_ec;
      if (!item.is_regular_file(file_ec) || item.path().extension() != ".mcap") continue;
      if (auto key = key_of(item.path())) {  // else gone since the directory was read
        files.emplace_back(item.path().filename().string(), std::move(*key));
      }
    }
  }
  // The newest files first, so that the runs a fresh gateway decodes for its list and keeps
  // (while the cache has room) are those a browser opens next.
  std::sort(files.begin(), files.end(), [](const auto& x, const auto& y) {
    return x.second.mtime_unix_ns > y.second.mtime_unix_ns;
  });
  std::vector<std::pair<std::int64_t, json>> sorted;  // newest first by this key
  std::map<std::string, std::pair<FileKey, json>> seen;
  for (const auto& [name, key] : files) {
    json entry;
    if (const auto e = st.entries.find(key.path); e != st.entries.end() && e->second.first == key) {
      entry = e->second.second;
    } else if (const auto hit = st.cached(key)) {
      entry = hit->entry;
    } else {
      try {
        auto loaded = st.read(name, key);
        entry = loaded->entry;
        if (st.lru.size() < st.cache_size) st.lru.push_back(std::move(loaded));
      } catch (const LibraryError&) {
        entry = st.entries.at(key.path).second;  // the row with the reader's error
      }
    }
    // Newest first: by when the run started, or for an unreadable file when it was written.
    const std::int64_t start = entry.value("start_wall_ns", std::int64_t{0});
    sorted.emplace_back(start > 0 ? start : key.mtime_unix_ns, entry);
    seen[key.path] = {key, std::move(entry)};
  }
  st.entries = std::move(seen);  // rows of deleted files go
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& x, const auto& y) {
    if (x.first != y.first) return x.first > y.first;
    return x.second["name"] < y.second["name"];
  });
  for (auto& [_, entry] : sorted) rows.push_back(std::move(entry));
  return json{{"dir", dir_.string()}, {"exists", exists}, {"recordings", std::move(rows)}}.dump();
}

std::string RecordingLibrary::metadata_json(const std::string& name) {
  std::lock_guard lock(state_->mutex);
  const auto loaded = load(name);
  const review::Recording& r = loaded->recording;
  const review::Summary& s = loaded->summary;
  const review::PlantSeries& p = r.plant;
  json m = loaded->entry;
  json names = json::array();
  if (r.info) {
    for (const auto& n : r.info->channel_names()) names.push_back(n.to_string());
  }
  m["channels"] = p.channel_count;
  m["channel_names"] = names;
  m["signals"] = LiveFeed::signal_names(static_cast<std::size_t>(p.channel_count));
  m["sample_period_s"] = period_of(r);
  // The run's extent, in the terms of the series' t0 and t1 (null without a tick).
  m["t0_s"] = p.size() == 0 ? json(nullptr) : json(p.t_s.front());
  m["t1_s"] = p.size() == 0 ? json(nullptr) : json(p.t_s.back());
  m["first_seq"] = p.size() == 0 ? json(nullptr) : json(p.seq.front());
  m["last_seq"] = p.size() == 0 ? json(nullptr) : json(p.seq.back());
  m["software"] = s.software;
  m["tags"] = s.tags;
  json steps = json::array();
  for (const auto& st : s.steps) {
    steps.push_back({{"seq", st.seq},
                     {"t_s", st.t_s},
                     {"from_m", st.from_m},
                     {"to_m", st.to_m},
                     {"controller", st.controller},
                     {"settled", st.metrics.settled},
                     {"settling_time_s", st.metrics.settling_time_s},  // NaN (null): never
                     {"overshoot_fraction", st.metrics.overshoot_fraction},
                     {"rise_time_s", st.metrics.rise_time_s},
                     {"peak_time_s", st.metrics.peak_time_s},
                     {"steady_state_error_m", st.metrics.steady_state_error},
                     {"steady_state_std_m", st.metrics.steady_state_std}});
  }
  m["steps"] = std::move(steps);
  json switches = json::array();
  for (const auto& sw : s.switches) {
    switches.push_back({{"seq", sw.seq},
                        {"t_s", time_of_seq(r, sw.seq)},
                        {"from", sw.from},
                        {"to", sw.to},
                        {"voltage_jump_v", sw.voltage_jump_v},
                        {"contiguous", sw.contiguous}});
  }
  m["switches"] = std::move(switches);
  json events = json::array();
  for (const auto& e : r.events) {
    json ev = {{"t_s", time_of_seq(r, e.plant_seq())},
               {"plant_seq", e.plant_seq()},
               {"event_seq", e.event_seq()},
               {"wall_ns", e.wall_ns()},
               {"kind", e.kind()},
               {"kind_name", event_kind_name(e.kind())},
               {"subject", e.subject().to_string()},
               {"text", e.text().to_string()},
               {"request_id", e.request_id()}};
    if (e.kind() == wire::EVENT_TRIP) {
      ev["trip_cause"] = e.trip_cause();
      ev["trip_cause_name"] = supervisor::trip_cause_name(e.trip_cause());
    }
    events.push_back(std::move(ev));
  }
  m["events"] = std::move(events);
  m["loop"] = json::parse(review::format_loop_json(s.loop));
  return m.dump();
}

SeriesWindow RecordingLibrary::series(const std::string& name, std::optional<double> t0_s,
                                      std::optional<double> t1_s, int width) {
  std::lock_guard lock(state_->mutex);
  const auto loaded = load(name);
  const review::PlantSeries& p = loaded->recording.plant;
  const double first = p.size() == 0 ? 0.0 : p.t_s.front();
  const double last = p.size() == 0 ? 0.0 : p.t_s.back();
  const double t0 = t0_s.value_or(first), t1 = t1_s.value_or(last);
  if ((t0_s || t1_s) && !(t0 < t1)) {
    throw LibraryError(400, "t0 (" + std::to_string(t0) + " s) must be less than t1 (" +
                                std::to_string(t1) + " s); the run spans " + std::to_string(first) +
                                " .. " + std::to_string(last) + " s");
  }
  return decimate_window(p, t0, t1, std::clamp(width, 1, kMaxWidth));
}

std::vector<std::uint8_t> RecordingLibrary::series_frame(const std::string& name,
                                                         std::optional<double> t0_s,
                                                         std::optional<double> t1_s, int width) {
  SeriesWindow w = series(name, t0_s, t1_s, width);
  PlotFrame frame;
  frame.frame_seq = 1;
  frame.buckets = std::move(w.buckets);
  std::vector<std::uint8_t> out;
  encode_plot_frame(frame, w.signals.size(), out);
  return out;
}

std::string RecordingLibrary::compare_json(const std::string& a, const std::string& b,
                                           const std::string& align, int width, double pre_s,
                                           double window_s) {
  review::CompareOptions options;
  try {
    options.align = review::parse_align(align);
  } catch (const std::invalid_argument&) {
    throw LibraryError(
        400, "align: " + in_quotes(align) + " is not one of step, levitate, switch, trip, start");
  }
  if (!(pre_s >= 0) || !(window_s >= 0)) {
    throw LibraryError(400, "pre and window: seconds, not negative");
  }
  options.pre_s = pre_s;
  options.window_s = window_s;
  std::lock_guard lock(state_->mutex);
  const auto run_a = load(a);
  const auto run_b = load(b);  // the cache holds at least two: a stays
  const std::vector<const review::Recording*> runs{&run_a->recording, &run_b->recording};
  review::Comparison c;
  try {
    c = review::compare_runs(runs, options);
  } catch (const review::NotARecording& e) {  // other rigs, no event to align on, no overlap
    throw LibraryError(422, e.what());
  }
  json j = json::parse(review::format_comparison_json(c));
  const int w = std::clamp(width, 1, kMaxWidth);
  const review::RunComparison& rc = c.against_baseline.front();
  j["a"] = a;
  j["b"] = b;
  j["width"] = w;
  j["window_s"] = {rc.window_start_s, rc.window_end_s};
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const review::RunFigures& f = c.runs[k];
    json& run = j["runs"][k];
    run["name"] = k == 0 ? a : b;
    run["offset_s"] = f.offset_s;
    // Channel 0's four traces on the aligned axis: zero at the event (plus the offset).
    run["series"] = series_json(decimate_window(runs[k]->plant, rc.window_start_s, rc.window_end_s,
                                                w, 1, f.align_t_s + f.offset_s));
  }
  return j.dump();
}

LibraryReply RecordingLibrary::handle(std::string_view target) {
  try {
    const auto q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const Query query = parse_query(q == std::string_view::npos ? "" : target.substr(q + 1));
    if (path == "/api/compare") {
      const std::string a = required_param(query, "a", "the baseline recording's name");
      const std::string b = required_param(query, "b", "the other recording's name");
      const auto align = query.find("align");
      return {200, "application/json",
              compare_json(a, b, align == query.end() ? "step" : align->second, width_param(query),
                           seconds_param(query, "pre").value_or(0.0),
                           seconds_param(query, "window").value_or(0.0))};
    }
    constexpr std::string_view kRoot = "/api/recordings";
    if (path == kRoot || path == "/api/recordings/") return {200, "application/json", list_json()};
    if (!path.starts_with("/api/recordings/")) {
      throw LibraryError(404, "no such endpoint: " + in_quotes(path));
    }
    const std::string_view rest = path.substr(kRoot.size() + 1);
    const auto slash = rest.find('/');
    const std::string name = percent_decoded(rest.substr(0, slash), "recording name", false);
    const std::string_view what =
        slash == std::string_view::npos ? std::string_view() : rest.substr(slash + 1);
    if (what.empty()) return {200, "application/json", metadata_json(name)};
    if (what == "series") {
      const auto t0 = seconds_param(query, "t0");
      const auto t1 = seconds_param(query, "t1");
      const auto frame = series_frame(name, t0, t1, width_param(query));
      return {200, "application/octet-stream", std::string(frame.begin(), frame.end())};
    }
    throw LibraryError(404, "no such endpoint: " + in_quotes(path) +
                                " (a recording has its metadata and /series)");
  } catch (const LibraryError& e) {
    return text_reply(e.status, e.what());
  } catch (const std::exception& e) {
    return text_reply(500, std::string("internal error: ") + e.what());
  }
}

}  // namespace maglev::dashboard
