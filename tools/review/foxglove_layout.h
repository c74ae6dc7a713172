// A Foxglove / Lichtblick layout for a recording: what a user opening the file should see.
#pragma once

#include <string>
#include <vector>

namespace maglev::review {

/// What a layout is made for: the rig's channel names (PlantInfo's, in channel order) and the
/// controllers whose commands the recording holds, each plotted by its own id.
struct LayoutSubject {
  std::string rig;
  std::vector<std::string> channel_names;
  std::vector<std::string> controller_ids;
  bool scenario = false;  ///< the recording has plant/scenario (a simulated rig's true values)
};

/// The subject of the recording at `path` (its "rig" metadata and its channels); throws
/// NotARecording for what the review tool cannot read.
LayoutSubject layout_subject_of(const std::string& path);

/// A Foxglove layout (the JSON its "Import layout" takes): per channel, gap with reference,
/// coil current, and voltage (applied, and each controller's command) from the per-tick
/// channels; the plant's mode, the active controller and the supervisor's state as state
/// transitions; the supervisor's events. Message paths name the recorded topics as they are
/// ("plant/sample.gap_m[0]"), plotted against log time, which per tick is plant time.
std::string foxglove_layout_json(const LayoutSubject& subject);

}  // namespace maglev::review
