// The lead-lag law as a controller_node plugin: the one file that knows the plugin ABI
// (config/controller_plugin.h). parse_design() reads lead_lag.yaml's `design:` block through the
// host's strict reader; build() derives the law from the rig's model (design_lead_lag), which
// refuses it unless the sampled closed loop is stable.
#include <memory>
#include <stdexcept>
#include <string>

#include "config/controller_plugin.h"
#include "lead_lag.h"

namespace my_controller {
namespace {

namespace plugin = maglev::plugin;

struct LeadLagDesign final : plugin::Design {
  LeadLagGains gains;
};

class LeadLagPlugin final : public plugin::ControllerPlugin {
 public:
  std::string_view type_name() const override { return "lead_lag"; }
  std::string_view summary() const override {
    return "lead-lag on the measured gap, current command with equilibrium feedforward "
           "(examples/my_controller)";
  }

  std::unique_ptr<plugin::Design> parse_design(plugin::DesignReader& design) const override {
    auto parsed = std::make_unique<LeadLagDesign>();
    LeadLagGains& g = parsed->gains;
    g.gain_a_per_m = design.positive_number("gain_a_per_m");
    g.lead_zero_rad_s = design.positive_number("lead_zero_rad_s");
    g.lead_pole_rad_s = design.positive_number("lead_pole_rad_s");
    if (!(g.lead_pole_rad_s > g.lead_zero_rad_s)) {
      design.fail("lead_pole_rad_s", "must be above lead_zero_rad_s (" +
                                         std::to_string(g.lead_zero_rad_s) + "): a lead");
    }
    g.lag_zero_rad_s = design.positive_number("lag_zero_rad_s");
    g.lag_pole_rad_s = design.positive_number("lag_pole_rad_s");
    if (!(g.lag_pole_rad_s <= g.lag_zero_rad_s)) {
      design.fail("lag_pole_rad_s", "must be at most lag_zero_rad_s (" +
                                        std::to_string(g.lag_zero_rad_s) + "): a lag");
    }
    g.current_loop_bandwidth_rad_s = design.positive_number("current_loop_bandwidth_rad_s");
    return parsed;
  }

  std::unique_ptr<maglev::core::Controller> build(
      const plugin::Design& design, const plugin::BuildContext& context) const override {
    const LeadLagGains& gains = dynamic_cast<const LeadLagDesign&>(design).gains;
    // The feedforward is the single-magnet force law's equilibrium current: the ball's alone.
    if (context.rig.model != "ball" || context.rig.channel_count != 1) {
      throw std::runtime_error(
          "lead_lag is designed for the ball (model 'ball', one channel); rig '" +
          context.rig.name + "' is model '" + context.rig.model + "' with " +
          std::to_string(context.rig.channel_count) + " channels");
    }
    // Throws, naming the unstable poles, unless the sampled closed loop is stable.
    return design_lead_lag(gains, context.rig.model_linearization, context.sample_period_s,
                           context.voltage_limits);
  }
};

}  // namespace
}  // namespace my_controller

MAGLEV_CONTROLLER_PLUGIN(my_controller::LeadLagPlugin)
