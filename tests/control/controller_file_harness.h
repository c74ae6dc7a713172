#pragma once

// Test harness for controller files: load one as controller_node does, write a variant of a
// shipped file next to it (so that its relative rig path still resolves), expect a ConfigError at
// a file, line and key, and measure a takeover from another controller on a simulator.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "config/controller_registry.h"
#include "config/rig_config.h"
#include "core/controller.h"

namespace maglev::config::testing {

inline std::filesystem::path source(const std::string& relative) {
  return std::filesystem::path(MAGLEV_SOURCE_DIR) / relative;
}
inline std::filesystem::path controller_file(const std::string& name) {
  return source("config/controllers/" + name);
}

/// A controller file as controller_node holds it: the parsed file, its design rig, the law.
struct Loaded {
  ControllerConfig config;
  RigConfig rig;
  std::unique_ptr<core::Controller> law;
};

/// load_controller → load_design_rig → make_controller, as controller_node does.
inline Loaded load(const std::filesystem::path& file) {
  Loaded l;
  l.config = load_controller(file);
  l.rig = load_design_rig(l.config);
  l.law = make_controller(l.config, l.rig);
  return l;
}

/// A shipped controller file with `from` replaced by `to` (a bad value, an extra key), written to
/// the temp directory with its `../rigs/` path made absolute so that it still names the shipped
/// rigs; removed when the object goes. line() is where the replacement landed, for the expected
/// error's line.
class Variant {
 public:
  Variant(const std::string& name, const std::string& from, const std::string& to)
      : path_(std::filesystem::temp_directory_path() /
              ("maglev_variant_" + std::to_string(::getpid()) + "_" + name)) {
    std::string text = read_text_file(controller_file(name));
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    line_ =
        1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    const std::string rigs = "../rigs/";
    const auto rig_at = text.find(rigs);
    if (rig_at != std::string::npos) {
      text.replace(rig_at, rigs.size(), source("config/rigs").string() + "/");
    }
    std::ofstream(path_) << text;
  }
  ~Variant() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  int line() const { return line_; }  ///< line of the replaced text

 private:
  std::filesystem::path path_;
  int line_ = 0;
};

inline void expect_error(const std::filesystem::path& file, int line, const std::string& key,
                         const std::string& what) {
  try {
    load(file);
    ADD_FAILURE() << "no ConfigError (expected " << key << ": " << what << ")";
  } catch (const ConfigError& e) {
    std::printf("  rejected as expected: %s\n", e.what());
    EXPECT_EQ(e.file, file.string()) << e.what();
    if (line > 0) {
      EXPECT_EQ(e.line, line) << e.what();
    }
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

/// What a switch from one controller to another looked like on the applied command.
struct Takeover {
  double first_output_error_v;  ///< |new law's first command − the PID's command it replaces|
  double largest_step_v;        ///< largest change of the applied command around the switch
};

/// `pid` active for `shadow_ticks` with `law` tracking in standby, then `law` active: the first
/// command of `law` against what the PID would have sent at that tick.
template <class Plant>
inline Takeover takeover(Plant& plant, double ts, core::Controller& pid, core::Controller& law,
                         int shadow_ticks, double reference_gap_m) {
  std::array<double, core::kMaxChannels> applied{}, from_pid{}, from_law{};
  const int channels = law.channel_count();
  Takeover out{0.0, 0.0};
  for (int k = 0; k < shadow_ticks + 200; ++k) {
    core::PlantSignals s;
    plant.measure(s);
    s.seq = static_cast<std::uint64_t>(k);
    for (int c = 0; c < channels; ++c) {
      s.reference_m[static_cast<std::size_t>(c)] = reference_gap_m;
      s.applied_voltage_v[static_cast<std::size_t>(c)] = applied[static_cast<std::size_t>(c)];
    }
    pid.track(s);
    pid.step(s, from_pid);
    law.track(s);
    law.step(s, from_law);
    plant.advance(applied, ts);
    const bool law_active = k >= shadow_ticks;
    if (k == shadow_ticks) {
      for (int c = 0; c < channels; ++c) {
        const auto cu = static_cast<std::size_t>(c);
        out.first_output_error_v =
            std::max(out.first_output_error_v, std::abs(from_law[cu] - from_pid[cu]));
      }
    }
    const auto& next = law_active ? from_law : from_pid;
    if (k > shadow_ticks - 20 && k < shadow_ticks + 20) {
      out.largest_step_v = std::max(out.largest_step_v, std::abs(next[0] - applied[0]));
    }
    applied = next;
  }
  return out;
}
}  // namespace maglev::config::testing
