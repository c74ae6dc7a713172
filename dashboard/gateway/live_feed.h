// Everything the gateway tells its browsers, per client: decimated plots and control messages.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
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

/// One controller's command for one tick, as controller/trace carries it.
struct LiveCommand {
  std::uint64_t sample_seq = 0;  ///< the plant tick it answers
  std::uint32_t controller_key = 0;
  std::size_t channels = 0;
  const double* voltage_v = nullptr;  ///< requested coil voltages [V]
};

/// The connected browsers and what waits for each: a DisplayDecimator of its own (its window
/// and width decide the bucket) and a ClientOutbox. The DDS side feeds ticks, controllers'
/// commands and control messages in; the web side takes frames out at display rate
/// (make_frames()) and sends what each outbox holds. The latest state and plant info are kept
/// so a client that connects later starts with them.
///
/// Each controller's own command (the active one's and every shadow's) is plotted beside the
/// plant's signals, in one of kCommandSlots slots bound to its key: plant/trace and
/// controller/trace are separate topics whose batches for the same ticks come in either order,
/// so ticks wait `hold_s` of wall time in a ring indexed by tick before they are decimated, and
/// a command that comes later than that is counted, not plotted. Thread-safe (one mutex; ticks
/// and commands arrive in batches of 100 at ~100 Hz per writer).
class LiveFeed {
 public:
  /// Controllers plotted at once; a further one takes the slot of the one silent longest.
  static constexpr std::size_t kCommandSlots = 4;
  /// Ticks the join ring holds: 0.4 s at 10 kHz, well past `hold_s`.
  static constexpr std::size_t kHoldTicks = 4096;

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

  /// The feed of rig `rig` (its name only goes into the hello); ticks wait `hold_s` [s of wall
  /// time] for their commands (0: none wait, a command is plotted only if it came first).
  explicit LiveFeed(std::string rig = "", double hold_s = 0.0);

  /// The plant's signals for `channels` channels: "gap_m[0]", "reference_m[0]", ... (also the
  /// series of a recording, RecordingLibrary).
  static std::vector<std::string> signal_names(std::size_t channels);
  /// The live plot's: the plant's, then per slot and channel "command_v.slot0[0]", ...
  static std::vector<std::string> live_signal_names(std::size_t channels);

  const std::string& rig() const { return rig_; }

  /// A new client; its outbox starts with the hello (role, rig, every rig in `rigs` — just this
  /// one when empty — and signals) and the latest state.
  std::shared_ptr<Client> connect(Role role, std::vector<std::string> rigs = {});
  void disconnect(std::uint64_t id);
  /// The client's view: `window_s` of plant time over `width_px` pixels (one bucket a pixel).
  void set_view(std::uint64_t id, double window_s, int width_px);

  void add_ticks(const std::vector<LiveTick>& ticks,
                 std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  /// One controller's commands (a controller/trace batch).
  void add_commands(const std::vector<LiveCommand>& commands);
  /// The controller id of `key` (its status says), for the slot's label.
  void name_controller(std::uint32_t key, const std::string& id);
  /// To every client, never dropped. `latest_key` non-empty: also kept as the newest of its kind
  /// (state, plant info) for clients that connect later.
  void broadcast(const std::string& json, const std::string& latest_key = "");
  /// To one client (a request's answer).
  void send_to(std::uint64_t id, const std::string& json);
  /// Encodes each client's buckets since the last call into its outbox; returns the clients
  /// that have something to send.
  std::vector<std::shared_ptr<Client>> make_frames(
      std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());

  std::size_t clients() const;
  /// Plot frames dropped for slow browsers, over the clients connected now.
  std::uint64_t frames_dropped() const;
  /// The newest message kept under `latest_key` (broadcast()), e.g. "state" or "plant_info";
  /// empty when none came yet.
  std::string latest(const std::string& latest_key) const;
  /// Commands not plotted: later than their tick's hold, or of a fifth controller while four
  /// others are all still talking.
  std::uint64_t commands_unplotted() const;

 private:
  /// A tick of the join ring: its plant values once plant/trace brought them, and the slots'
  /// commands (NaN until one comes). Its values live in ring_values_.
  struct Held {
    std::uint64_t seq = 0;
    double t_s = 0.0;
    bool used = false, has_plant = false;
  };
  struct Slot {
    std::uint32_t key = 0;
    bool bound = false;
    std::uint64_t last_seq = 0;
  };

  std::string hello(const Client& c) const;
  std::size_t signals() const { return (4 + kCommandSlots) * std::max<std::size_t>(channels_, 1); }
  void set_channels(std::size_t channels);
  /// The ring entry of `seq`, releasing older ticks to make room; nullptr when `seq` is older
  /// than the ticks already released.
  float* hold(std::uint64_t seq, Held*& entry);
  /// Decimates, in tick order, every held tick before `end_seq`.
  void release_until(std::uint64_t end_seq);
  void release_due(std::chrono::steady_clock::time_point now);
  int slot_of(std::uint32_t key, std::uint64_t seq);
  void announce_slots();

  const std::string rig_;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, std::shared_ptr<Client>> clients_;
  std::uint64_t next_id_ = 1;
  const std::chrono::steady_clock::duration hold_;
  std::size_t channels_ = 0;  // of the newest tick
  std::map<std::string, std::string> latest_;
  std::vector<Held> ring_;
  std::vector<float> ring_values_;  // signals() per ring entry
  bool ring_started_ = false;
  std::uint64_t release_next_ = 0;  // the oldest tick not yet released
  std::uint64_t newest_plant_seq_ = 0;
  /// Per plant/trace batch: the tick after its last, and when it came.
  std::deque<std::pair<std::uint64_t, std::chrono::steady_clock::time_point>> arrivals_;
  std::array<Slot, kCommandSlots> slots_{};
  std::map<std::uint32_t, std::string> controller_ids_;
  std::uint64_t commands_unplotted_ = 0;
};

}  // namespace maglev::dashboard
