// maglev-design: controller synthesis from the command line. Wiring only: YAML mode designs a
// controller file for a rig (yaml_design.h); JSON mode runs one operation (json_ops.h) on one
// JSON object read from stdin and answers with one JSON object on stdout.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "config/config_error.h"
#include "config/rig_config.h"
#include "tools/design/json_ops.h"
#include "tools/design/yaml_design.h"

namespace {

/// JSON mode: every failure, including unparsable input, is an {"error": …} object on stdout
/// and exit code 1, so a calling script needs to parse only one kind of answer.
int run_json(const std::string& op) {
  using nlohmann::json;
  const std::string input{std::istreambuf_iterator<char>(std::cin),
                          std::istreambuf_iterator<char>()};
  try {
    const json request = json::parse(input);
    std::cout << maglev::design_tool::run_operation(op, request).dump() << "\n";
    return 0;
  } catch (const json::parse_error& e) {
    std::cout << json{{"error", std::string("input is not valid JSON: ") + e.what()}}.dump()
              << "\n";
  } catch (const std::exception& e) {
    std::cout << json{{"error", e.what()}}.dump() << "\n";
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "maglev-design: controller synthesis.\n"
      "  YAML mode:  maglev-design --rig RIG.yaml --design DESIGN.yaml --out CONTROLLER.yaml\n"
      "  JSON mode:  maglev-design care|place|c2d|hinf < request.json > answer.json"};
  app.require_subcommand(0, 1);
  std::string rig_path, design_path, out_path;
  app.add_option("--rig", rig_path, "rig file the design is based on")->check(CLI::ExistingFile);
  app.add_option("--design", design_path,
                 "design file (method place | lqr | hinf_dia and its keys, tools/design/README.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_path,
                 "controller file to write (type state_space, or hinf_dia for method hinf_dia)");
  for (std::string_view op : maglev::design_tool::kOperations) {
    const char* help = op == "care"    ? "{A,B,Q,R} -> {X,K,closed_loop_poles,residual}"
                       : op == "place" ? "{A,B,poles} -> {K,closed_loop_poles}, eig(A - B K)"
                       : op == "c2d"   ? "{A,B,C,D,Ts,method,prewarp_rad_s?} -> {Ad,Bd,Cd,Dd}"
                                     : "{A,B1,B2,C1,C2,D11,D12,D21,D22,gamma} -> {Ak,Bk,Ck,Dk,...}";
    app.add_subcommand(std::string(op), help);
  }
  CLI11_PARSE(app, argc, argv);
  for (const CLI::App* sub : app.get_subcommands()) return run_json(sub->get_name());
  if (rig_path.empty() || design_path.empty() || out_path.empty()) {
    std::cerr << "maglev-design: YAML mode needs --rig, --design and --out (or give an "
                 "operation: care, place, c2d, hinf)\n";
    return 2;
  }
  try {
    const maglev::config::RigConfig rig = maglev::config::load_rig(rig_path);
    const maglev::design_tool::YamlDesignResult result =
        maglev::design_tool::design_from_yaml(rig, design_path, out_path);
    std::ofstream out(out_path);
    out << result.controller_yaml;
    if (!out) throw std::runtime_error("cannot write " + out_path);
    std::cout << result.report << "wrote " << out_path << "\n";
    return 0;
  } catch (const std::exception& e) {
    // A refused design's message starts with its report, which already names the tool.
    const std::string what = e.what();
    std::cerr << (what.starts_with("maglev-design: ") ? "" : "maglev-design: ") << what << "\n";
    return 1;
  }
}
