#include "tools/review/recording_index.h"

#include <algorithm>
#include <ctime>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "tools/review/recording.h"
#include "tools/review/summary.h"

namespace maglev::review {

namespace {

std::string iso_utc(std::uint64_t wall_ns) {
  if (wall_ns == 0) return "";
  const std::time_t seconds = static_cast<std::time_t>(wall_ns / 1'000'000'000ULL);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

IndexEntry entry_of(const Recording& r) {
  IndexEntry e;
  const Summary s = summarise(r);
  e.rig = s.rig;
  e.clock_mode = s.clock_mode;
  e.start_utc = iso_utc(r.first_log_ns);
  e.duration_s = s.duration_s;
  e.samples = s.samples;
  for (const auto& [key, id] : r.controller_ids) e.controllers.push_back(id);
  std::sort(e.controllers.begin(), e.controllers.end());
  e.steps = s.steps.size();
  e.switches = s.switches.size();
  e.trips = s.trips;
  e.notes = s.notes;
  e.operator_name = s.operator_name;
  e.lost_samples = r.missing_samples + r.reported_dropped;
  e.recovered = r.recovered;
  return e;
}

std::string joined(const std::vector<std::string>& items, const char* separator) {
  std::string out;
  for (const auto& item : items) {
    if (!out.empty()) out += separator;
    out += item;
  }
  return out;
}

}  // namespace

std::vector<IndexEntry> index_directory(
    const std::filesystem::path& dir,
    const std::function<void(std::size_t, std::size_t, const std::string&)>& progress) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw std::runtime_error(dir.string() + ": not a directory");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& item : std::filesystem::recursive_directory_iterator(dir)) {
    if (item.is_regular_file() && item.path().extension() == ".mcap") files.push_back(item.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<IndexEntry> entries;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string relative = std::filesystem::relative(files[i], dir).string();
    if (progress) progress(i, files.size(), relative);
    IndexEntry e;
    try {
      e = entry_of(load_recording(files[i].string()));
    } catch (const std::exception& error) {
      e = IndexEntry{};
      e.error = error.what();
    }
    e.file = relative;
    entries.push_back(std::move(e));
  }
  return entries;
}

std::string format_index_text(const std::vector<IndexEntry>& entries) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"file", "rig", "mode", "start (UTC)", "duration", "operator", "controllers",
                  "steps", "switches", "trips", "notes", "lost"});
  for (const auto& e : entries) {
    if (!e.error.empty()) {
      rows.push_back({e.file, "unreadable: " + e.error});
      continue;
    }
    std::ostringstream duration;
    duration << std::fixed << std::setprecision(1) << e.duration_s << " s";
    std::string trips = e.trips.empty() ? "0" : std::to_string(e.trips.size());
    rows.push_back({e.file + (e.recovered ? " (no footer)" : ""), e.rig, e.clock_mode, e.start_utc,
                    duration.str(), e.operator_name.empty() ? "-" : e.operator_name,
                    joined(e.controllers, ","), std::to_string(e.steps), std::to_string(e.switches),
                    trips, std::to_string(e.notes.size()), std::to_string(e.lost_samples)});
  }
  std::vector<std::size_t> width(rows.front().size(), 0);
  for (const auto& row : rows) {
    if (row.size() != width.size()) continue;  // an unreadable file's row runs on
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::ostringstream out;
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      out << row[c];
      if (c + 1 < row.size())
        out << std::string(width[c] - std::min(width[c], row[c].size()) + 2, ' ');
    }
    out << "\n";
  }
  if (entries.empty()) out << "(no .mcap files)\n";
  // The trips' causes and the notes, which do not fit a column.
  for (const auto& e : entries) {
    for (const auto& t : e.trips) out << e.file << ": trip " << t << "\n";
    for (const auto& n : e.notes) out << e.file << ": note " << n << "\n";
  }
  return out.str();
}

std::string format_index_json(const std::vector<IndexEntry>& entries) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& e : entries) {
    nlohmann::json row;
    row["file"] = e.file;
    if (!e.error.empty()) {
      row["error"] = e.error;
      j.push_back(row);
      continue;
    }
    row["rig"] = e.rig;
    row["clock_mode"] = e.clock_mode;
    row["start_utc"] = e.start_utc;
    row["duration_s"] = e.duration_s;
    row["samples"] = e.samples;
    row["controllers"] = e.controllers;
    row["steps"] = e.steps;
    row["switches"] = e.switches;
    row["trips"] = e.trips;
    row["notes"] = e.notes;
    row["operator"] = e.operator_name;
    row["lost_samples"] = e.lost_samples;
    row["recovered"] = e.recovered;
    j.push_back(row);
  }
  return j.dump(2) + "\n";
}

}  // namespace maglev::review
