// A directory of recordings as one table: what each run was, at a glance.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace maglev::review {

/// One recording of a directory as `maglev-review list` shows it: the rig and clock mode, when it
/// started (the first message's wall time) and how long the plant ran (plant time, first to last
/// tick), who ran it, the controllers that announced themselves, how many reference steps,
/// controller switches, trips and notes it holds, and the samples lost (seqs missing from the plant
/// trace plus those the plant reported dropped). A file that cannot be read keeps its row, with
/// `error` set and nothing else, so one bad file does not hide the others.
struct IndexEntry {
  std::string file;  ///< path relative to the listed directory
  std::string error;
  std::string rig, clock_mode;
  std::string start_utc;  ///< ISO 8601, e.g. 2026-12-18T12:14:33Z
  double duration_s = 0.0;
  std::uint64_t samples = 0;
  std::vector<std::string> controllers;
  std::size_t steps = 0, switches = 0;
  std::vector<std::string> trips;
  std::vector<std::string> notes;  ///< the operator's notes, "who: text"
  std::string operator_name;       ///< supervisor run --operator
  std::uint64_t lost_samples = 0;
  bool recovered = false;  ///< no valid footer: a crashed recorder's file, read by scan
};

/// Every `.mcap` under `dir` (recursively), sorted by path; `progress(done, total, file)` is
/// called before each file is read, since a long run takes a while to decode. Throws
/// std::runtime_error if `dir` is not a directory.
std::vector<IndexEntry> index_directory(
    const std::filesystem::path& dir,
    const std::function<void(std::size_t, std::size_t, const std::string&)>& progress = {});

std::string format_index_text(const std::vector<IndexEntry>& entries);
std::string format_index_json(const std::vector<IndexEntry>& entries);

}  // namespace maglev::review
