#include "dashboard/gateway/rig_set.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace maglev::dashboard {

bool RigSet::add(std::shared_ptr<LiveRig> rig) {
  std::lock_guard lock(mutex_);
  for (const auto& r : rigs_) {
    if (r->name == rig->name) return false;
  }
  rigs_.push_back(std::move(rig));
  return true;
}

std::shared_ptr<LiveRig> RigSet::find(std::string_view name) const {
  std::lock_guard lock(mutex_);
  if (name.empty()) return rigs_.empty() ? nullptr : rigs_.front();
  for (const auto& r : rigs_) {
    if (r->name == name) return r;
  }
  return nullptr;
}

bool RigSet::contains(std::string_view name) const { return !name.empty() && find(name); }

std::vector<std::shared_ptr<LiveRig>> RigSet::all() const {
  std::lock_guard lock(mutex_);
  return rigs_;
}

std::vector<std::string> RigSet::names() const {
  std::vector<std::string> names;
  for (const auto& r : all()) names.push_back(r->name);
  return names;
}

std::uint64_t RigSet::frames_dropped() const {
  std::uint64_t n = 0;
  for (const auto& r : all()) n += r->feed.frames_dropped();
  return n;
}

std::uint64_t RigSet::commands_unplotted() const {
  std::uint64_t n = 0;
  for (const auto& r : all()) n += r->feed.commands_unplotted();
  return n;
}

std::size_t RigSet::clients() const {
  std::size_t n = 0;
  for (const auto& r : all()) n += r->feed.clients();
  return n;
}

std::string RigSet::rigs_json() const {
  using nlohmann::json;
  // A kept message is the gateway's own JSON; parsed again so the answer nests it as an object.
  const auto latest = [](const LiveFeed& feed, const std::string& key) {
    const std::string text = feed.latest(key);
    return text.empty() ? json(nullptr) : json::parse(text, nullptr, false);
  };
  json rigs = json::array();
  for (const auto& r : all()) {
    rigs.push_back({{"name", r->name},
                    {"plant_info", latest(r->feed, "plant_info")},
                    {"state", latest(r->feed, "state")},
                    {"clients", r->feed.clients()}});
  }
  return json{{"rigs", rigs}}.dump();
}

std::string RigSet::unknown_rig_text(std::string_view name) const {
  std::string known;
  for (const auto& n : names()) known += (known.empty() ? "'" : ", '") + n + "'";
  return "this gateway serves no rig '" + std::string(name) + "'; it serves " +
         (known.empty() ? std::string("none yet") : known) + " (GET /api/rigs)\n";
}

bool RigSet::valid_name(std::string_view name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

std::optional<std::string> RigSet::rig_of_partition(std::string_view partition) {
  constexpr std::string_view kPrefix = "rig/";
  if (!partition.starts_with(kPrefix)) return std::nullopt;
  const std::string_view name = partition.substr(kPrefix.size());
  if (!valid_name(name)) return std::nullopt;
  return std::string(name);
}

}  // namespace maglev::dashboard
