// hinfmc linearize: the arm's parameters and its linearizations at rest.
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "hinfmc/base/errors.hpp"
#include "hinfmc/base/output.hpp"
#include "hinfmc/cli/argument_parsing.hpp"
#include "hinfmc/cli/commands.hpp"
#include "hinfmc/config/config.hpp"
#include "hinfmc/sim/arm.hpp"

namespace hinfmc::cli {

using namespace hinfmc::study;

namespace {

struct LinearizeOptions {
  std::string config_path;
  std::string payload_text;
  std::vector<std::string> points;
  std::string json_path;
};

Eigen::Vector2d parse_point(const std::string& text) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    throw InputError("--at '" + text + "': expected TH1,TH2 in radians");
  return Eigen::Vector2d(parse_real(text.substr(0, comma), "--at TH1"),
                         parse_real(text.substr(comma + 1), "--at TH2"));
}

Json arm_to_json(const sim::ArmParameters& arm) {
  Json j;
  j["link_mass"] = arm.link_mass;
  j["link_length"] = arm.link_length;
  j["com"] = arm.com;
  j["inertia_about_com"] = arm.inertia_about_com;
  j["friction"] = arm.friction;
  j["payload"] = arm.payload;
  j["gravity"] = arm.gravity;
  j["units"] = {{"link_mass", "kg"},          {"link_length", "m"},
                {"com", "m from the joint"},  {"inertia_about_com", "kg m^2"},
                {"friction", "N m s/rad"},    {"payload", "kg at the tip of link 2"},
                {"gravity", "m/s^2 along -y"}};
  return j;
}

void run_linearize(const LinearizeOptions& options) {
  Config config = options.config_path.empty() ? default_config() : load_config(options.config_path);
  if (!options.payload_text.empty()) {
    config.arm.payload = parse_real(options.payload_text, "--payload", 0.0);
    try {
      config.arm.validate();  // the range the arm model is built for, as in [arm] payload
    } catch (const std::invalid_argument& error) {
      throw InputError("--payload '" + options.payload_text + "': " + error.what());
    }
  }
  std::vector<Eigen::Vector2d> points = config.operating_points;
  if (!options.points.empty()) {
    points.clear();
    for (const std::string& text : options.points) points.push_back(parse_point(text));
  }
  require_writable_file(options.json_path, "--json", {options.config_path});

  sim::Arm arm(config.arm);
  Json out;
  out["config"] = config.source;
  out["state"] =
      "x = [theta1, theta1_dot, theta2, theta2_dot]; theta1 from the downward "
      "vertical, theta2 relative to link 1 (rad, rad/s)";
  out["arm"] = arm_to_json(config.arm);
  out["points"] = Json::array();
  for (const Eigen::Vector2d& q : points) {
    const sim::Linearization lin = arm.linearize(q);
    Json point;
    point["q"] = vector_to_json(lin.q);
    point["tau"] = vector_to_json(lin.tau);
    point["A"] = to_json(lin.A);
    point["B"] = to_json(lin.B);
    out["points"].push_back(std::move(point));
  }
  write_file_atomically(options.json_path, out.dump(2) + "\n", "--json");
  std::cout << "linearized the arm at " << points.size() << " operating point"
            << (points.size() == 1 ? "" : "s") << " (payload " << config.arm.payload
            << " kg); wrote " << options.json_path << '\n';
}

}  // namespace

void add_linearize(CLI::App& app) {
  auto options = std::make_shared<LinearizeOptions>();
  CLI::App* sub = app.add_subcommand(
      "linearize",
      "Linearize the Simbody arm at rest under the gravity-compensating torque: A = df/dx, "
      "B = df/dtau at each operating point (default: the two polytope vertex points)");
  sub->add_option("--config", options->config_path, "Configuration file (TOML, see examples/)");
  sub->add_option("--payload", options->payload_text, "Payload mass at the tip (kg)");
  sub->add_option("--at", options->points,
                  "Operating point TH1,TH2 in radians (repeatable; replaces the default points)")
      ->allow_extra_args(false);
  sub->add_option("--json", options->json_path, "Output JSON file")->required();
  sub->callback([options] { run_linearize(*options); });
}

}  // namespace hinfmc::cli
