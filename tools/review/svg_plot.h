// A dependency-free SVG plot of a recording: what a person looks at after a run.
#pragma once

#include <string>

#include "tools/review/recording.h"

namespace maglev::review {

/// Two stacked panels over plant time: gap and reference [mm], applied voltage [V];
/// controller switches and trips drawn as vertical markers, the active controller
/// named in the legend. Long runs are decimated to min/max per pixel column, so spikes
/// stay visible. Returns the SVG document.
std::string plot_svg(const Recording& recording, int width_px = 1000, int height_px = 560);

}  // namespace maglev::review
