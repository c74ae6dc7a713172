// The model's prediction of the input sensitivity a multisine injection measures on the running
// loop: the rig's linearisation sampled with a zero-order hold, the loop's one-sample
// computational delay, and the controller exactly as the registry builds it for the rig — not a
// re-derivation of its law, but the real core::Controller object excited sample by sample.
#pragma once

#include <complex>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "config/controller_config.h"
#include "config/rig_config.h"
#include "core/controller.h"
#include "core/design/margins.h"
#include "core/linear_model.h"

namespace maglev::review {

/// The discrete frequency response of a linear controller law from its impulse responses: for
/// each input (gap of channel 0 … m−1, then coil current of channel 0 … m−1) the change of every
/// output voltage, h[n], after a small impulse at n = 0 from the operating point. A law with an
/// integrator settles to a constant c ≠ 0, which is taken as the step c/(1 − z⁻¹) beyond the
/// recorded samples, so K(z) = Σ (h[n] − c)·z⁻ⁿ + c/(1 − z⁻¹) is exact once h has settled.
class ControllerResponse {
 public:
  using Factory = std::function<std::unique_ptr<core::Controller>()>;
  /// Excites two fresh controllers from `make` side by side around `operating` (gaps, currents,
  /// references and the applied voltage of the operating point), one undisturbed, one with an
  /// impulse on one input, h = their difference / the impulse: linear laws give their exact
  /// response whether or not the operating point is an equilibrium of theirs. Each run warms up
  /// at the operating point (track() then sees its own last output, as an active controller
  /// does), applies the impulse, and runs until every output has settled (its change per sample
  /// below 1e-10 of its peak for 2000 samples) or `max_samples` have passed. Throws
  /// std::runtime_error if the law does not settle (unstable or very slow) or clamps.
  ControllerResponse(const Factory& make, const core::PlantSignals& operating,
                     std::size_t max_samples = 400000);

  int channel_count() const { return channels_; }
  /// K(e^{jωTs}) as an m × 2m matrix (columns: gaps, then currents) [V/m], [V/A].
  Eigen::MatrixXcd at(double omega_rad_s) const;
  /// Whether the law reads the coil current of any channel at all.
  bool uses_current() const { return uses_current_; }
  /// Samples kept per input (the longest settling).
  std::size_t length() const { return length_; }

 private:
  struct Impulse {
    std::vector<double> h;     // [n·m + output]: h[n] − tail, per unit of the input
    std::vector<double> tail;  // [output]: the constant h settles to (an integrator's step)
    std::size_t length = 0;    // samples in h
  };
  int channels_ = 0;
  double ts_ = 1e-4;
  bool uses_current_ = false;
  std::size_t length_ = 0;
  std::vector<Impulse> inputs_;  // 2m
};

/// One line of a prediction.
struct PredictedLine {
  double frequency_hz = 0.0;
  std::complex<double> s;
};

struct SensitivityPrediction {
  int channel = 0;
  /// Margins of the loop broken at channel's plant input (others closed), L = 1/S_cc − 1:
  /// |S|max over a fine grid up to Nyquist, its frequency and ISO 14839-3 zone among them.
  core::design::StabilityMargins margins;
  std::vector<PredictedLine> lines;  ///< S_cc at the requested frequencies
  std::vector<PredictedLine> curve;  ///< S_cc on a log grid, for plots
  std::size_t controller_samples = 0;
};

/// S = (I − z⁻¹·K(z)·P(z))⁻¹ at the plant input, the (channel, channel) element: P the rig's
/// linearisation (linearize_rig) with ZOH at the rig's Ts, outputs its gaps and — when the law
/// reads them — its coil currents (the states driven only by their own channel's input: the
/// coil equation, or a current amplifier's first-order loop); z⁻¹ the one sample between sample
/// k and its answer's tick; K the controller from config::make_controller(controller, rig).
/// `line_frequencies_hz` are also evaluated, and `curve` from curve_low_hz to Nyquist. Throws
/// std::runtime_error when the law reads a current the linearisation has no state for.
SensitivityPrediction predict_sensitivity(const config::RigConfig& rig,
                                          const config::ControllerConfig& controller, int channel,
                                          const std::vector<double>& line_frequencies_hz,
                                          double curve_low_hz = 1.0);

}  // namespace maglev::review
