#include "core/disturbance.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace maglev::core {
namespace {

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

using Complex = std::complex<double>;

/// Bilinear map of an analogue pole or zero: z = (2fs + s)/(2fs − s).
Complex bilinear(Complex s, double sample_rate_hz) {
  const double two_fs = 2.0 * sample_rate_hz;
  return (two_fs + s) / (two_fs - s);
}

/// Prewarped analogue frequency of a digital one [rad/s], so the bilinear map puts it back at f.
double prewarp(double frequency_hz, double sample_rate_hz) {
  return 2.0 * sample_rate_hz * std::tan(std::numbers::pi * frequency_hz / sample_rate_hz);
}

/// Denominator of a section from two poles that are a conjugate pair or both real.
Biquad section_from_poles(Complex p1, Complex p2) {
  Biquad b;
  b.a1 = -(p1 + p2).real();
  b.a2 = (p1 * p2).real();
  return b;
}

/// Butterworth prototype pole k of order n (unit cutoff, left half-plane; k < n/2 is above the
/// real axis, k = (n − 1)/2 is −1 for odd n).
Complex prototype_pole(int k, int order) {
  return std::polar(1.0, std::numbers::pi * (2.0 * k + order + 1.0) / (2.0 * order));
}

void check_design(int order, double low_hz, double high_hz, double sample_rate_hz, bool band_pass) {
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw std::invalid_argument("butterworth: sample rate must be > 0");
  }
  if (order < 1 || order > IirCascade::kMaxSections) {
    throw std::invalid_argument("butterworth: order must be in [1, 8], got " +
                                std::to_string(order));
  }
  if (band_pass && !(low_hz > 0.0)) {
    throw std::invalid_argument("butterworth: band-pass low edge must be > 0 Hz");
  }
  if (!(high_hz > low_hz) || !(high_hz < 0.45 * sample_rate_hz)) {
    throw std::invalid_argument("butterworth: need " + std::string(band_pass ? "low < " : "0 < ") +
                                "high < 0.45·fs (" + std::to_string(0.45 * sample_rate_hz) +
                                " Hz), got high = " + std::to_string(high_hz) + " Hz");
  }
}

void require(bool ok, std::size_t index, const char* field, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("disturbance[" + std::to_string(index) + "]." + field + ": " +
                                what);
  }
}

}  // namespace

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void Xoshiro256::reseed(std::uint64_t seed) {
  SplitMix64 mix(seed);
  for (auto& word : s_) word = mix.next();
  has_spare_ = false;
  spare_ = 0.0;
}

void Xoshiro256::set_state(const std::array<std::uint64_t, 4>& state) {
  s_ = state;
  has_spare_ = false;
  spare_ = 0.0;
}

std::uint64_t Xoshiro256::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Xoshiro256::uniform() {
  // (k + 0.5)·2^-53 for k in [0, 2^53): never 0 or 1, so log() below stays finite.
  return (static_cast<double>(next() >> 11) + 0.5) * 0x1.0p-53;
}

double Xoshiro256::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = 0.0, v = 0.0, s = 0.0;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

std::complex<double> Biquad::response(std::complex<double> z) const {
  const Complex zi = 1.0 / z;
  return (b0 + zi * (b1 + zi * b2)) / (1.0 + zi * (a1 + zi * a2));
}

void IirCascade::add_section(const Biquad& section) {
  if (count_ >= kMaxSections) throw std::invalid_argument("IirCascade: more than 8 sections");
  sections_[static_cast<std::size_t>(count_++)] = section;
}

double IirCascade::process(double x) {
  for (int i = 0; i < count_; ++i) x = sections_[static_cast<std::size_t>(i)].process(x);
  return x;
}

void IirCascade::reset_state() {
  for (auto& s : sections_) s.s1 = s.s2 = 0.0;
}

std::complex<double> IirCascade::response(double frequency_hz, double sample_rate_hz) const {
  const Complex z = std::polar(1.0, 2.0 * std::numbers::pi * frequency_hz / sample_rate_hz);
  Complex h = 1.0;
  for (int i = 0; i < count_; ++i) h *= sections_[static_cast<std::size_t>(i)].response(z);
  return h;
}

double IirCascade::noise_power_gain() const {
  IirCascade copy = *this;
  copy.reset_state();
  double total = 0.0;
  double y = copy.process(1.0);
  total += y * y;
  // Blocks of 4096 samples until one adds less than 1e-15 of the total; a 0.1 Hz band edge at
  // 10 kHz decays over ~10^5 samples, so the cap (10^8) is never the stopping reason in practice.
  for (long block = 0; block < 25000; ++block) {
    double block_energy = 0.0;
    for (int n = 0; n < 4096; ++n) {
      y = copy.process(0.0);
      block_energy += y * y;
    }
    total += block_energy;
    if (block_energy < 1e-15 * total) break;
  }
  return total;
}

IirCascade design_butterworth_lowpass(int order, double cutoff_hz, double sample_rate_hz) {
  check_design(order, 0.0, cutoff_hz, sample_rate_hz, false);
  const double wc = prewarp(cutoff_hz, sample_rate_hz);
  IirCascade cascade;
  for (int k = 0; k < order / 2; ++k) {
    const Complex z = bilinear(wc * prototype_pole(k, order), sample_rate_hz);
    Biquad b = section_from_poles(z, std::conj(z));
    // Two zeros at z = −1 (s = ∞); gain for unity at DC: H(1) = 4g/(1 + a1 + a2).
    const double g = (1.0 + b.a1 + b.a2) / 4.0;
    b.b0 = g;
    b.b1 = 2.0 * g;
    b.b2 = g;
    cascade.add_section(b);
  }
  if (order % 2 == 1) {
    const double z = bilinear(Complex(-wc, 0.0), sample_rate_hz).real();
    Biquad b;
    b.a1 = -z;
    const double g = (1.0 - z) / 2.0;  // one zero at z = −1, unity at DC
    b.b0 = g;
    b.b1 = g;
    cascade.add_section(b);
  }
  return cascade;
}

IirCascade design_butterworth_bandpass(int order, double low_hz, double high_hz,
                                       double sample_rate_hz) {
  check_design(order, low_hz, high_hz, sample_rate_hz, true);
  const double wl = prewarp(low_hz, sample_rate_hz);
  const double wh = prewarp(high_hz, sample_rate_hz);
  const double w0 = std::sqrt(wl * wh);
  const double bandwidth = wh - wl;
  // Digital image of the analogue centre: where each section is normalised to unit gain.
  const double centre_hz =
      std::atan(w0 / (2.0 * sample_rate_hz)) * sample_rate_hz / std::numbers::pi;
  const Complex z_centre = std::polar(1.0, 2.0 * std::numbers::pi * centre_hz / sample_rate_hz);
  IirCascade cascade;
  auto add = [&](Complex z1, Complex z2) {
    Biquad b = section_from_poles(z1, z2);
    b.b0 = 1.0;  // zeros at z = +1 (s = 0) and z = −1 (s = ∞): 1 − z⁻²
    b.b1 = 0.0;
    b.b2 = -1.0;
    const double g = 1.0 / std::abs(b.response(z_centre));
    b.b0 = g;
    b.b2 = -g;
    cascade.add_section(b);
  };
  // Low-pass → band-pass: each prototype pole p becomes s = pB/2 ± sqrt((pB/2)² − ω0²).
  for (int k = 0; k < order / 2; ++k) {
    const Complex half = prototype_pole(k, order) * (bandwidth / 2.0);
    const Complex root = std::sqrt(half * half - w0 * w0);
    const Complex z1 = bilinear(half + root, sample_rate_hz);
    const Complex z2 = bilinear(half - root, sample_rate_hz);
    add(z1, std::conj(z1));  // the conjugate prototype pole supplies the conjugates
    add(z2, std::conj(z2));
  }
  if (order % 2 == 1) {
    const Complex half(-bandwidth / 2.0, 0.0);
    const Complex root = std::sqrt(half * half - w0 * w0);  // real or imaginary: a valid pair
    add(bilinear(half + root, sample_rate_hz), bilinear(half - root, sample_rate_hz));
  }
  return cascade;
}

DisturbanceProgram::DisturbanceProgram(int channel_count, double sample_period_s,
                                       const std::vector<DisturbanceSpec>& sources)
    : channel_count_(channel_count), sample_period_s_(sample_period_s) {
  if (channel_count < 1 || channel_count > kMaxChannels) {
    throw std::invalid_argument("DisturbanceProgram: channel_count must be in [1, " +
                                std::to_string(kMaxChannels) + "]");
  }
  if (!(sample_period_s > 0.0) || !std::isfinite(sample_period_s)) {
    throw std::invalid_argument("DisturbanceProgram: sample_period_s must be > 0");
  }
  const double fs = 1.0 / sample_period_s;
  auto channel_ok = [&](int c) { return c >= 0 && c < channel_count; };
  const std::string channel_range = "must be in [0, " + std::to_string(channel_count - 1) + "]";
  sources_.reserve(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const DisturbanceSpec& spec = sources[i];
    if (const auto* step = std::get_if<StepForce>(&spec)) {
      require(channel_ok(step->channel), i, "channel", channel_range);
      require(std::isfinite(step->amplitude_n), i, "amplitude_n", "must be finite");
      require(std::isfinite(step->at_s), i, "at_s", "must be finite");
      require(step->until_s > step->at_s, i, "until_s", "must be > at_s");
      sources_.emplace_back(*step);
    } else if (const auto* sine = std::get_if<SineForce>(&spec)) {
      require(channel_ok(sine->channel), i, "channel", channel_range);
      require(std::isfinite(sine->amplitude_n), i, "amplitude_n", "must be finite");
      require(sine->frequency_hz >= 0.0 && sine->frequency_hz < 0.5 * fs, i, "frequency_hz",
              "must be in [0, fs/2) = [0, " + std::to_string(0.5 * fs) + ")");
      require(std::isfinite(sine->phase_rad), i, "phase_rad", "must be finite");
      require(std::isfinite(sine->start_s), i, "start_s", "must be finite");
      require(sine->stop_s > sine->start_s, i, "stop_s", "must be > start_s");
      sources_.emplace_back(*sine);
    } else if (const auto* unbalance = std::get_if<RotatingUnbalance>(&spec)) {
      require(channel_ok(unbalance->channel_x), i, "channel_x", channel_range);
      require(channel_ok(unbalance->channel_y), i, "channel_y", channel_range);
      require(unbalance->channel_x != unbalance->channel_y, i, "channel_y",
              "must differ from channel_x");
      require(unbalance->mass_eccentricity_kg_m >= 0.0 &&
                  std::isfinite(unbalance->mass_eccentricity_kg_m),
              i, "mass_eccentricity_kg_m", "must be finite and >= 0");
      require(std::isfinite(unbalance->speed_rad_s), i, "speed_rad_s", "must be finite");
      require(std::isfinite(unbalance->phase_rad), i, "phase_rad", "must be finite");
      require(std::isfinite(unbalance->start_s), i, "start_s", "must be finite");
      UnbalanceState state;
      state.spec = *unbalance;
      state.speed_rad_s = unbalance->speed_rad_s;
      state.anchor_time_s = 0.0;
      state.anchor_phase_rad = unbalance->phase_rad;
      sources_.emplace_back(state);
    } else if (const auto* noise = std::get_if<BandLimitedNoise>(&spec)) {
      require(channel_ok(noise->channel), i, "channel", channel_range);
      require(noise->rms_n >= 0.0 && std::isfinite(noise->rms_n), i, "rms_n",
              "must be finite and >= 0");
      require(noise->psd_n2_per_hz >= 0.0 && std::isfinite(noise->psd_n2_per_hz), i,
              "psd_n2_per_hz", "must be finite and >= 0");
      require((noise->rms_n > 0.0) != (noise->psd_n2_per_hz > 0.0), i, "rms_n",
              "give exactly one of rms_n and psd_n2_per_hz, > 0");
      require(noise->low_hz >= 0.0, i, "low_hz", "must be >= 0");
      require(noise->high_hz > noise->low_hz && noise->high_hz < 0.45 * fs, i, "high_hz",
              "must be in (low_hz, 0.45·fs = " + std::to_string(0.45 * fs) + ")");
      require(noise->filter_order >= 1 && noise->filter_order <= IirCascade::kMaxSections, i,
              "filter_order", "must be in [1, 8]");
      require(std::isfinite(noise->start_s), i, "start_s", "must be finite");
      require(noise->stop_s > noise->start_s, i, "stop_s", "must be > start_s");
      NoiseState state;
      state.spec = *noise;
      state.filter =
          noise->low_hz > 0.0
              ? design_butterworth_bandpass(noise->filter_order, noise->low_hz, noise->high_hz, fs)
              : design_butterworth_lowpass(noise->filter_order, noise->high_hz, fs);
      // White sequence at fs with variance σ² has one-sided PSD 2σ²/fs; the filter's passband
      // gain is 1. For an RMS target, σ² = rms²/Σh² makes the output variance exactly rms².
      state.white_sigma_n = noise->psd_n2_per_hz > 0.0
                                ? std::sqrt(noise->psd_n2_per_hz * fs / 2.0)
                                : noise->rms_n / std::sqrt(state.filter.noise_power_gain());
      state.rng.reseed(noise->seed);
      sources_.emplace_back(state);
    }
  }
  initial_ = sources_;
}

double DisturbanceProgram::noise_at(NoiseState& noise, double t_s) const {
  const double ticks = std::round(t_s / sample_period_s_);
  if (!(ticks >= 0.0)) return 0.0;
  const auto n = static_cast<std::int64_t>(ticks);
  if (n < noise.next_index - 1) {  // time went back: replay from the seed
    noise.rng.reseed(noise.spec.seed);
    noise.filter.reset_state();
    noise.next_index = 0;
    noise.value_n = 0.0;
  }
  while (noise.next_index <= n) {
    noise.value_n = noise.filter.process(noise.white_sigma_n * noise.rng.gaussian());
    ++noise.next_index;
  }
  return noise.value_n;
}

const ChannelArray& DisturbanceProgram::force_at(double t_s) {
  force_n_.fill(0.0);
  for (Source& source : sources_) {
    if (auto* step = std::get_if<StepForce>(&source)) {
      if (t_s >= step->at_s && t_s < step->until_s) {
        force_n_[static_cast<std::size_t>(step->channel)] += step->amplitude_n;
      }
    } else if (auto* sine = std::get_if<SineForce>(&source)) {
      if (t_s >= sine->start_s && t_s < sine->stop_s) {
        force_n_[static_cast<std::size_t>(sine->channel)] +=
            sine->amplitude_n *
            std::sin(2.0 * std::numbers::pi * sine->frequency_hz * t_s + sine->phase_rad);
      }
    } else if (auto* unbalance = std::get_if<UnbalanceState>(&source)) {
      if (t_s >= unbalance->spec.start_s) {
        const double w = unbalance->speed_rad_s;
        const double theta = unbalance->anchor_phase_rad + w * (t_s - unbalance->anchor_time_s);
        const double magnitude_n = unbalance->spec.mass_eccentricity_kg_m * w * w;
        force_n_[static_cast<std::size_t>(unbalance->spec.channel_x)] +=
            magnitude_n * std::cos(theta);
        force_n_[static_cast<std::size_t>(unbalance->spec.channel_y)] +=
            magnitude_n * std::sin(theta);
      }
    } else if (auto* noise = std::get_if<NoiseState>(&source)) {
      const double value = noise_at(*noise, t_s);  // advanced even outside the window
      if (t_s >= noise->spec.start_s && t_s < noise->spec.stop_s) {
        force_n_[static_cast<std::size_t>(noise->spec.channel)] += value;
      }
    }
  }
  return force_n_;
}

bool DisturbanceProgram::set_unbalance_speed(std::size_t source_index, double speed_rad_s,
                                             double t_s) {
  if (source_index >= sources_.size() || !std::isfinite(speed_rad_s)) return false;
  auto* unbalance = std::get_if<UnbalanceState>(&sources_[source_index]);
  if (unbalance == nullptr) return false;
  unbalance->anchor_phase_rad += unbalance->speed_rad_s * (t_s - unbalance->anchor_time_s);
  // Keep the accumulated angle small so that cos/sin stay accurate over long runs.
  unbalance->anchor_phase_rad = std::remainder(unbalance->anchor_phase_rad, 2.0 * std::numbers::pi);
  unbalance->anchor_time_s = t_s;
  unbalance->speed_rad_s = speed_rad_s;
  return true;
}

void DisturbanceProgram::reset() {
  std::copy(initial_.begin(), initial_.end(), sources_.begin());
  force_n_.fill(0.0);
}

double Quantiser::step() const { return bits == 0 ? 0.0 : (max - min) / std::ldexp(1.0, bits); }

double Quantiser::apply(double value) const {
  if (bits == 0) return value;
  const double q = step();
  const double last_code = std::ldexp(1.0, bits) - 1.0;
  const double code = std::clamp(std::floor((value - min) / q + 0.5), 0.0, last_code);
  return min + code * q;
}

void Quantiser::validate(const char* what) const {
  if (bits == 0) return;
  if (bits < 1 || bits > 32) {
    throw std::invalid_argument(std::string(what) + ": ADC bits must be 0 or in [1, 32]");
  }
  if (!std::isfinite(min) || !std::isfinite(max) || !(max > min)) {
    throw std::invalid_argument(std::string(what) + ": ADC range needs finite max > min");
  }
}

void MeasurementModel::validate(const char* what) const {
  if (!(noise_sigma >= 0.0) || !std::isfinite(noise_sigma)) {
    throw std::invalid_argument(std::string(what) + ": noise sigma must be finite and >= 0");
  }
  if (!std::isfinite(offset)) throw std::invalid_argument(std::string(what) + ": offset");
  adc.validate(what);
}

SensorModel::SensorModel(const MeasurementModel& gap_m, const MeasurementModel& current_a,
                         std::uint64_t seed)
    : gap_(gap_m), current_(current_a), seed_(seed), rng_(seed) {
  gap_.validate("gap sensor");
  current_.validate("current sensor");
}

double SensorModel::measure(const MeasurementModel& model, double true_value) {
  double value = true_value + model.offset;
  if (model.noise_sigma > 0.0) value += model.noise_sigma * rng_.gaussian();
  return model.adc.apply(value);
}

void SensorModel::apply(PlantSignals& signals) {
  const int n = std::clamp(signals.channel_count, 0, kMaxChannels);
  // Gap then current per channel: a fixed draw order keeps the sequence reproducible.
  for (int c = 0; c < n; ++c) {
    const auto i = static_cast<std::size_t>(c);
    signals.gap_m[i] = measure(gap_, signals.gap_m[i]);
    signals.coil_current_a[i] = measure(current_, signals.coil_current_a[i]);
  }
}

bool ActuatorSaturation::apply(std::span<double> voltage_v) const {
  if (!enabled) return false;
  bool clipped = false;
  for (double& v : voltage_v) {
    const double limited = std::clamp(v, min_v, max_v);
    clipped = clipped || (limited != v && !std::isnan(v));  // NaN passes: the guard's job
    v = limited;
  }
  return clipped;
}

void ActuatorSaturation::validate() const {
  if (!enabled) return;
  if (!std::isfinite(min_v) || !std::isfinite(max_v) || !(max_v > min_v)) {
    throw std::invalid_argument("actuator saturation: need finite max_v > min_v");
  }
}

RotorSpeedProfile::RotorSpeedProfile(double initial_rad_s, std::vector<RotorSpeedChange> changes)
    : initial_rad_s_(initial_rad_s), changes_(std::move(changes)) {
  if (!std::isfinite(initial_rad_s_))
    throw std::invalid_argument("rotor speed: the initial speed is not finite");
  double free_from_s = 0.0;  // the previous change's ramp has ended by then
  for (std::size_t i = 0; i < changes_.size(); ++i) {
    const auto& c = changes_[i];
    const std::string at = "rotor speed change " + std::to_string(i) + ": ";
    if (!std::isfinite(c.at_s) || c.at_s < free_from_s)
      throw std::invalid_argument(at + "at_s must be >= 0 and after the previous change's ramp");
    if (!std::isfinite(c.speed_rad_s))
      throw std::invalid_argument(at + "speed_rad_s is not finite");
    if (!std::isfinite(c.ramp_s) || c.ramp_s < 0.0)
      throw std::invalid_argument(at + "ramp_s must be >= 0");
    free_from_s = c.at_s + c.ramp_s;
  }
}

double RotorSpeedProfile::at(double t_s) const {
  double speed = initial_rad_s_;
  for (const auto& c : changes_) {
    if (t_s < c.at_s) break;
    if (c.ramp_s > 0.0 && t_s < c.at_s + c.ramp_s)
      return speed + (c.speed_rad_s - speed) * (t_s - c.at_s) / c.ramp_s;
    speed = c.speed_rad_s;
  }
  return speed;
}

}  // namespace maglev::core
