// Everything the gateway tells its browsers, per client: decimated plots and control messages.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dashboard/gateway/access.h"
#include "dashboard/gateway/client_outbox.h"
#include "dashboard/gateway/display_decimator.h"

namespace maglev::dashboard {

/// One tick as the gateway plots it: plant time and, per channel, gap, reference, current and
/// applied voltage (the order of LiveFeed::signal_names()).
struct LiveTick {
  std::uint64_t seq = 0;
  double t_s = 0.0;
  std::size_t channels = 0;
  const double* gap_m = nullptr;
  const double* reference_m = nullptr;
  const double* coil_current_a = nullptr;
  const double* applied_voltage_v = nullptr;
};

/// The connected browsers and what waits for each: a DisplayDecimator of its own (its window
/// and width decide the bucket) and a ClientOutbox. The DDS side feeds ticks and control
/// messages in; the web side takes frames out at display rate (make_frames()) and sends what
/// each outbox holds. The latest state and plant info are kept so a client that connects
/// later starts with them. Thread-safe (one mutex; ticks arrive in batches of 100 at ~100 Hz).
class LiveFeed {
 public:
  struct Client {
    std::uint64_t id = 0;
    Role role = Role::kViewer;
    /// Every rig its gateway served when it connected (its hello says so; the browser's rig
    /// selector re-fetches /api/rigs for newer ones).
    std::vector<std::string> rigs;
    ClientOutbox outbox;
    std::unique_ptr<DisplayDecimator> decimator;
    /// The buckets of the decimator a new view replaced, sent before the new one's: a view
    /// change loses no tick.
    std::vector<Bucket> carried;
    std::uint64_t frames = 0;
  };

  /// The feed of rig `rig` (its name only goes into the hello).
  explicit LiveFeed(std::string rig = "");

  /// The plot's signals for `channels` channels: "gap_m[0]", "reference_m[0]", ...
  static std::vector<std::string> signal_names(std::size_t channels);

  const std::string& rig() const { return rig_; }

  /// A new client; its outbox starts with the hello (role, rig, every rig in `rigs` — just this
  /// one when empty — and signals) and the latest state.
  std::shared_ptr<Client> connect(Role role, std::vector<std::string> rigs = {});
  void disconnect(std::uint64_t id);
  /// The client's view: `window_s` of plant time over `width_px` pixels (one bucket a pixel).
  void set_view(std::uint64_t id, double window_s, int width_px);

  void add_ticks(const std::vector<LiveTick>& ticks);
  /// To every client, never dropped. `latest_key` non-empty: also kept as the newest of its kind
  /// (state, plant info) for clients that connect later.
  void broadcast(const std::string& json, const std::string& latest_key = "");
  /// To one client (a request's answer).
  void send_to(std::uint64_t id, const std::string& json);
  /// Encodes each client's buckets since the last call into its outbox; returns the clients
  /// that have something to send.
  std::vector<std::shared_ptr<Client>> make_frames();

  std::size_t clients() const;
  /// Plot frames dropped for slow browsers, over the clients connected now.
  std::uint64_t frames_dropped() const;
  /// The newest message kept under `latest_key` (broadcast()), e.g. "state" or "plant_info";
  /// empty when none came yet.
  std::string latest(const std::string& latest_key) const;

 private:
  std::string hello(const Client& c) const;

  const std::string rig_;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, std::shared_ptr<Client>> clients_;
  std::uint64_t next_id_ = 1;
  std::size_t channels_ = 0;  // of the newest tick
  std::map<std::string, std::string> latest_;
  std::vector<float> scratch_;
};

}  // namespace maglev::dashboard
