#include "study/config.hpp"

#include <cmath>

#include "study/errors.hpp"
#include "study/toml_reader.hpp"

namespace hinfmc::study {

namespace {

constexpr double kPi = 3.14159265358979323846;

void read_arm(TomlReader& reader, sim::ArmParameters& arm) {
  arm.link_mass = reader.pair("link_mass", arm.link_mass);
  arm.link_length = reader.pair("link_length", arm.link_length);
  arm.com = reader.pair("com", arm.com);
  arm.inertia_about_com = reader.pair("inertia_about_com", arm.inertia_about_com);
  arm.friction = reader.pair("friction", arm.friction);
  arm.payload = reader.number("payload", arm.payload);
  arm.gravity = reader.number("gravity", arm.gravity);
  reader.reject_unknown_keys();
  try {
    arm.validate();
  } catch (const std::invalid_argument& error) {
    // ArmParameters names the field as "arm.<key>"; add the file.
    throw InputError(reader.where() + " " + std::string(error.what()).substr(4));
  }
}

void read_polytope(TomlReader& reader, std::vector<Eigen::Vector2d>& points) {
  if (reader.has("operating_points")) {
    const auto rows = reader.rows("operating_points", 2);
    if (rows.size() < 2)
      reader.fail("operating_points", "expected at least 2 operating points [θ1, θ2]");
    points.clear();
    for (const auto& row : rows) {
      if (std::abs(row[0]) > 2 * kPi || std::abs(row[1]) > 2 * kPi)
        reader.fail("operating_points", "expected angles in radians within [-2π, 2π]");
      points.emplace_back(row[0], row[1]);
    }
  }
  reader.reject_unknown_keys();
}

}  // namespace

Config default_config() {
  Config config;
  config.operating_points = {Eigen::Vector2d(0, 0), Eigen::Vector2d(kPi / 4, kPi / 4)};
  config.source = "built-in default";
  return config;
}

Config parse_config(const std::string& text, const std::string& name) {
  const toml::table root = parse_toml(text, name);
  Config config = default_config();
  config.source = name;
  config.text = text;
  TomlReader top(root, name + ":");
  if (const toml::table* arm = top.table("arm")) {
    TomlReader reader(*arm, name + ": [arm]");
    read_arm(reader, config.arm);
  }
  if (const toml::table* polytope = top.table("polytope")) {
    TomlReader reader(*polytope, name + ": [polytope]");
    read_polytope(reader, config.operating_points);
  }
  top.reject_unknown_keys();
  return config;
}

Config load_config(const std::string& path) {
  return parse_config(read_text_file(path, "configuration file"), path);
}

}  // namespace hinfmc::study
