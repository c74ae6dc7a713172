// The recordings directory served for review: list, a run's figures, decimated series, compare.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dashboard/gateway/display_decimator.h"

namespace maglev::review {
struct PlantSeries;
}

namespace maglev::dashboard {

/// What a review request answers, ready for HTTP: a status, a content type and the body (JSON,
/// a plot frame, or for an error one line of text saying what is wrong).
struct LibraryReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

/// A review request the library refuses: `status` is 400 (a malformed name or parameter), 404
/// (no such recording or endpoint) or 422 (a file that is not a readable recording; the text is
/// the reader's), what() one line naming the name or parameter.
struct LibraryError : std::runtime_error {
  LibraryError(int status_code, const std::string& text)
      : std::runtime_error(text), status(status_code) {}
  int status;
};

/// One window of a run reduced to display buckets: every tick whose time lies in [t0_s, t1_s]
/// is in exactly one bucket (a tick at t1_s in the last), so a one-tick spike survives any
/// zoom. A bucket is `bucket_s` = (t1_s − t0_s) / width wide and starts at t0_s + i·bucket_s;
/// buckets without a tick (a window zoomed in past one tick a pixel) are left out, so there are
/// at most `width`. Signals as LiveFeed::signal_names() names them.
struct SeriesWindow {
  std::vector<std::string> signals;
  double t0_s = 0.0, t1_s = 0.0, bucket_s = 0.0;
  int width = 0;
  std::uint64_t ticks = 0;  ///< ticks in the window
  std::vector<Bucket> buckets;
};

/// The ticks of `plant` whose time minus `t_zero_s` (an aligned time axis; 0: plant time) lies
/// in [t0_s, t1_s], reduced to `width` (≥ 1) buckets by a DisplayDecimator, for the first
/// `channels` channels (all of them when negative or more than the run has).
SeriesWindow decimate_window(const review::PlantSeries& plant, double t0_s, double t1_s, int width,
                             int channels = -1, double t_zero_s = 0.0);

/// The recordings of one directory (the supervisor's `recordings_dir`), served for review: the
/// list of its `.mcap` files (each read once per version of the file: an entry is kept per
/// path, size and mtime), a run's figures (steps with their metrics, switches, events in plant
/// time), decimated series as the live view's binary plot frame, and a comparison of two runs
/// by review::compare_runs with both runs' traces on the aligned axis. Decoded recordings are
/// kept in a small LRU keyed by path, mtime and size, so zooming does not re-read the MCAP and a
/// file that grows (a recording still being written) is read anew. Names are file names in the
/// directory, never paths: anything with '/' or ".." is refused before the file system is
/// touched. No sockets: handle() takes a request target and answers it; WebServer only carries
/// it. Thread-safe (one mutex; a load holds it, so requests wait for each other's loads).
class RecordingLibrary {
 public:
  static constexpr int kMaxWidth = 4000;
  static constexpr int kDefaultWidth = 1000;

  /// `dir` need not exist yet (the supervisor creates it on its first recording).
  explicit RecordingLibrary(std::filesystem::path dir, std::size_t cache_size = 4);
  ~RecordingLibrary();
  RecordingLibrary(const RecordingLibrary&) = delete;
  RecordingLibrary& operator=(const RecordingLibrary&) = delete;

  /// Whether `path` (a URL path without query) is one of the library's endpoints.
  static bool serves(std::string_view path);
  /// Answers a GET of `target` ("/api/recordings/NAME/series?t0=1&t1=2&width=800"), its query
  /// percent-decoded and unknown parameters (the token) ignored. Never throws: refusals are
  /// LibraryError's status and text, anything unexpected 500.
  LibraryReply handle(std::string_view target);

  /// The endpoints one by one (they throw LibraryError); JSON shapes in dashboard/README.md.
  std::string list_json();
  std::string metadata_json(const std::string& name);
  /// [t0_s, t1_s] defaults to the whole run; width is clamped to 1..kMaxWidth.
  SeriesWindow series(const std::string& name, std::optional<double> t0_s,
                      std::optional<double> t1_s, int width);
  /// The series as a plot frame (frame_codec.h), what the browser's live decoder reads.
  std::vector<std::uint8_t> series_frame(const std::string& name, std::optional<double> t0_s,
                                         std::optional<double> t1_s, int width);
  /// `align`: step, levitate, switch, trip or start; `pre_s`, `window_s` as review::
  /// CompareOptions (0: from the event to the end both runs have).
  std::string compare_json(const std::string& a, const std::string& b, const std::string& align,
                           int width, double pre_s = 0.0, double window_s = 0.0);

  const std::filesystem::path& dir() const { return dir_; }
  /// MCAP files decoded so far (list entries and cache misses): how a test sees the cache work.
  std::uint64_t loads() const;

 private:
  struct State;
  struct Loaded;
  /// The file of `name`; throws 400 for a malformed name, 404 for a missing file.
  std::filesystem::path path_of(const std::string& name) const;
  std::shared_ptr<const Loaded> load(const std::string& name);

  std::filesystem::path dir_;
  std::unique_ptr<State> state_;
};

}  // namespace maglev::dashboard
