// Disturbance forces, sensor imperfections and actuator saturation for simulated runs:
// deterministic, seedable signal generators evaluated at plant time, so that a scenario
// replays bit for bit and its inputs can be recorded like any other input.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <span>
#include <variant>
#include <vector>

#include "core/signals.h"

namespace maglev::core {

/// splitmix64 (Steele, Lea, Flood 2014): turns one 64-bit seed into a well-mixed stream. Used
/// only to expand a user seed into the 256-bit xoshiro state, as its authors recommend, so that
/// nearby seeds (1, 2, 3) still give unrelated sequences.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();

 private:
  std::uint64_t state_;
};

/// xoshiro256** 1.0 (Blackman, Vigna 2018) seeded through splitmix64, with uniform and Gaussian
/// draws. The integer stream is defined bit for bit by the algorithm, unlike std::mt19937 +
/// std::normal_distribution whose Gaussian output differs between standard libraries; a
/// scenario therefore replays identically on any platform. Gaussians use the Marsaglia polar
/// method (only sqrt, correctly rounded by IEEE 754, and log, within an ulp in every libm worth
/// using), so the doubles agree across platforms to that ulp at most. Never allocates.
class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed = 0) { reseed(seed); }
  void reseed(std::uint64_t seed);
  /// Sets the raw 256-bit state (not all zero), e.g. to check against the published reference
  /// outputs of xoshiro256**.
  void set_state(const std::array<std::uint64_t, 4>& state);
  std::uint64_t next();
  /// Uniform on the open interval (0, 1), from the top 53 bits.
  double uniform();
  /// Standard normal N(0, 1).
  double gaussian();

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// One second-order IIR section, y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x, run in
/// transposed direct form II (two state variables, good rounding behaviour for poles near z = 1,
/// which is where a 20 Hz band sampled at 10 kHz puts them). A first-order section has b2 = a2 = 0.
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
  double s1 = 0.0, s2 = 0.0;

  double process(double x) {
    const double y = b0 * x + s1;
    s1 = b1 * x - a1 * y + s2;
    s2 = b2 * x - a2 * y;
    return y;
  }
  std::complex<double> response(std::complex<double> z) const;
};

/// A cascade of at most kMaxSections biquads with fixed storage, so filtering a sample never
/// allocates. Designed by the Butterworth functions below.
class IirCascade {
 public:
  static constexpr int kMaxSections = 8;

  void add_section(const Biquad& section);
  double process(double x);
  void reset_state();
  int section_count() const { return count_; }
  /// Frequency response at `frequency_hz` for sample rate `sample_rate_hz`.
  std::complex<double> response(double frequency_hz, double sample_rate_hz) const;
  /// Σ h[n]² of the impulse response (the white-noise power gain), summed until the tail is
  /// below 1e-15 of the total; run once at construction, never per sample.
  double noise_power_gain() const;

 private:
  std::array<Biquad, kMaxSections> sections_{};
  int count_ = 0;
};

/// Digital Butterworth low-pass of `order` (1 … 8) with its −3 dB point at cutoff_hz, by the
/// bilinear transform with the cutoff prewarped (so |H|² = 1/(1 + (tan(πf/fs)/tan(πfc/fs))^(2n))
/// exactly, unity at DC). Throws std::invalid_argument unless 0 < cutoff_hz < 0.45·fs.
IirCascade design_butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz);
/// Digital Butterworth band-pass from the order-`order` (1 … 8) low-pass prototype by the
/// low-pass → band-pass transform (2·order poles, −20·order dB/decade on each side), both edges
/// prewarped, unity gain at the geometric centre. Throws unless 0 < low_hz < high_hz < 0.45·fs.
IirCascade design_butterworth_bandpass(int order, double low_hz, double high_hz,
                                       double sample_rate_hz);

/// A force step on one channel: amplitude_n from at_s until until_s (a pulse when until_s is
/// finite), zero otherwise. Positive force increases the gap (PlantModel convention).
struct StepForce {
  int channel = 0;
  double amplitude_n = 0.0;
  double at_s = 0.0;
  double until_s = 1e300;
};

/// amplitude_n·sin(2π·frequency_hz·t + phase_rad) on one channel for start_s ≤ t < stop_s. The
/// phase refers to t = 0 of plant time, not to start_s, so two sines of one scenario keep the
/// phase relation written in the file whatever their windows.
struct SineForce {
  int channel = 0;
  double amplitude_n = 0.0;
  double frequency_hz = 0.0;
  double phase_rad = 0.0;
  double start_s = 0.0;
  double stop_s = 1e300;
};

/// Rotor mass unbalance: the centrifugal force m·ε·ω² of a mass-eccentricity product m·ε
/// rotating at ω, projected onto two orthogonal bearing channels, F_x = m·ε·ω²·cos(θ),
/// F_y = m·ε·ω²·sin(θ), θ(t) = ω·t + γ (paper 002's unbalance). Zero before start_s.
struct RotatingUnbalance {
  int channel_x = 0;
  int channel_y = 1;
  double mass_eccentricity_kg_m = 0.0;
  double speed_rad_s = 0.0;
  double phase_rad = 0.0;
  double start_s = 0.0;
};

/// Band-limited Gaussian white noise on one channel. A white sequence at the plant's sample
/// rate fs is filtered by a Butterworth low-pass (low_hz = 0) or band-pass (low_hz > 0) of
/// filter_order. Its level is given either as the one-sided PSD inside the band (psd_n2_per_hz
/// > 0: the white sequence has variance psd·fs/2, the filter unity passband gain) or as the RMS of
/// the output (rms_n > 0: the white variance is scaled by the filter's exact noise power gain, so
/// the output variance is rms² even though a Butterworth's noise bandwidth exceeds its nominal
/// band, by 2.6 % for a 4th-order low-pass). Exactly one of the two is > 0. The filter runs
/// from t = 0 whatever start_s, so the noise is stationary when its window opens.
struct BandLimitedNoise {
  int channel = 0;
  double rms_n = 0.0;
  double psd_n2_per_hz = 0.0;
  double low_hz = 0.0;
  double high_hz = 20.0;
  int filter_order = 4;
  std::uint64_t seed = 1;
  double start_s = 0.0;
  double stop_s = 1e300;
};

/// What a scenario may ask for; one entry of a DisturbanceProgram.
using DisturbanceSpec = std::variant<StepForce, SineForce, RotatingUnbalance, BandLimitedNoise>;

/// Sums a list of disturbance sources into one force per channel, evaluated at plant time. Built
/// (and validated: channels, windows, filter bands against the sample rate) before the loop
/// starts; force_at() and set_unbalance_speed() then never allocate. Noise is generated per tick:
/// force_at(t) holds noise sample n = round(t/Ts) over the tick, advancing the generator as far
/// as t asks, and regenerates from the seed when t goes back (a rig reset), so the force is a
/// pure function of plant time and the scenario — what makes a run reproducible and its
/// recording explainable. Unbalance keeps a phase accumulator, so a speed change at run time
/// (a run-up) continues the rotation angle instead of jumping it.
class DisturbanceProgram {
 public:
  DisturbanceProgram() = default;
  /// Throws std::invalid_argument naming the source index and field.
  DisturbanceProgram(int channel_count, double sample_period_s,
                     const std::vector<DisturbanceSpec>& sources);

  int channel_count() const { return channel_count_; }
  double sample_period_s() const { return sample_period_s_; }
  std::size_t source_count() const { return sources_.size(); }
  bool empty() const { return sources_.empty(); }
  /// Total force per channel over the tick that starts at t_s [N]; channels ≥ channel_count are 0.
  const ChannelArray& force_at(double t_s);
  /// The force returned by the last force_at().
  const ChannelArray& last_force_n() const { return force_n_; }
  /// Changes the speed of unbalance source `source_index` from time t_s on, keeping θ continuous.
  /// Returns false (and changes nothing) if that source is not an unbalance.
  bool set_unbalance_speed(std::size_t source_index, double speed_rad_s, double t_s);
  /// Back to t = 0: noise generators reseeded, unbalance speeds and phases as configured.
  void reset();

 private:
  struct NoiseState {
    BandLimitedNoise spec;
    IirCascade filter;
    Xoshiro256 rng;
    double white_sigma_n = 0.0;
    std::int64_t next_index = 0;  // index of the next white sample to draw
    double value_n = 0.0;         // filter output for sample next_index − 1
  };
  struct UnbalanceState {
    RotatingUnbalance spec;
    double speed_rad_s = 0.0;
    double anchor_time_s = 0.0;  // θ(t) = anchor_phase_rad + speed·(t − anchor_time_s)
    double anchor_phase_rad = 0.0;
  };
  using Source = std::variant<StepForce, SineForce, UnbalanceState, NoiseState>;

  double noise_at(NoiseState& noise, double t_s) const;

  int channel_count_ = 0;
  double sample_period_s_ = 1e-4;
  std::vector<Source> sources_;
  std::vector<Source> initial_;  // for reset()
  ChannelArray force_n_{};
};

/// One change of a rotor's speed in a scenario: from plant time at_s the speed goes linearly to
/// speed_rad_s over ramp_s (0: at once) [s], [rad/s], [s].
struct RotorSpeedChange {
  double at_s = 0.0;
  double speed_rad_s = 0.0;
  double ramp_s = 0.0;
};

/// A rotor's speed over plant time: `initial_rad_s` until the first change, then each change's
/// ramp from wherever the speed was when it began. Changes are validated at construction (times
/// ascending, a change starting only after the previous ramp ended, finite speeds); at() is a
/// pure function of plant time and never allocates, so a reset rig replays the same run-up.
class RotorSpeedProfile {
 public:
  RotorSpeedProfile() = default;
  /// Throws std::invalid_argument naming the change index and field.
  RotorSpeedProfile(double initial_rad_s, std::vector<RotorSpeedChange> changes);
  bool empty() const { return changes_.empty(); }
  /// The speed at plant time t_s [rad/s].
  double at(double t_s) const;

 private:
  double initial_rad_s_ = 0.0;
  std::vector<RotorSpeedChange> changes_;
};

/// An ideal ADC's transfer: 2^bits codes over [min, max), levels at min + k·q with the step
/// q = (max − min)/2^bits, round-to-nearest (mid-tread: an input on a level reads exactly that
/// level, and 0 is a level whenever min is a multiple of q, as for [0, FS) or a symmetric range),
/// clipping to the first and last level. Inside [min − q/2, max − q/2] the error is at most q/2.
struct Quantiser {
  int bits = 0;  ///< 0: no quantisation
  double min = 0.0;
  double max = 0.0;

  double step() const;
  double apply(double value) const;
  /// Throws std::invalid_argument unless bits is 0 or 1 … 32 with max > min.
  void validate(const char* what) const;
};

/// The analogue chain of one measured quantity: reading = ADC(true + offset + N(0, σ²)). The
/// noise and offset sit before the converter because that is where they arise (sensor and
/// front-end), so a reading is always on an ADC level.
struct MeasurementModel {
  double noise_sigma = 0.0;  ///< standard deviation of the additive noise [unit of the quantity]
  double offset = 0.0;       ///< constant offset [unit of the quantity]
  Quantiser adc{};

  bool is_ideal() const { return noise_sigma == 0.0 && offset == 0.0 && adc.bits == 0; }
  void validate(const char* what) const;
};

/// Sensor imperfections applied to what a rig reports: one MeasurementModel for the gap and one
/// for the coil current, the same on every channel (a rig's sensors are one type), with its own
/// seeded generator so the noise replays identically and independently of the disturbance noise.
/// apply() overwrites gap_m and coil_current_a of the first channel_count channels; allocates
/// nothing.
class SensorModel {
 public:
  SensorModel() = default;
  SensorModel(const MeasurementModel& gap_m, const MeasurementModel& current_a, std::uint64_t seed);

  void apply(PlantSignals& signals);
  bool is_ideal() const { return gap_.is_ideal() && current_.is_ideal(); }
  const MeasurementModel& gap() const { return gap_; }
  const MeasurementModel& current() const { return current_; }
  void reset() { rng_.reseed(seed_); }

 private:
  double measure(const MeasurementModel& model, double true_value);

  MeasurementModel gap_{};
  MeasurementModel current_{};
  std::uint64_t seed_ = 0;
  Xoshiro256 rng_{0};
};

/// The power stage's own voltage limits, distinct from the plant guard's: a command beyond them is
/// clipped before it reaches the coil, as an amplifier rail would, whatever the guard allowed.
/// Disabled (pass-through) by default.
struct ActuatorSaturation {
  bool enabled = false;
  double min_v = 0.0;
  double max_v = 0.0;

  /// Clamps voltage_v in place; returns true when any entry was clipped.
  bool apply(std::span<double> voltage_v) const;
  void validate() const;
};

}  // namespace maglev::core
