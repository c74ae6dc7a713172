#include "config/plant_registry.h"

#include <array>

#include "config/amb_rotor_type.h"
#include "config/ball_plant_type.h"
#include "config/flexible_plate_type.h"
#include "config/magnet_plate_type.h"

namespace maglev::config {
namespace {

/// The table. A new plant model is one line here plus its parse/travel/linearize/build.
std::span<const PlantType> registry() {
  static const std::array<PlantType, 4> types{
      ball_plant_type(),
      magnet_plate_plant_type(),
      amb_rotor_plant_type(),
      flexible_plate_plant_type(),
  };
  return types;
}

}  // namespace

std::span<const PlantType> plant_types() { return registry(); }

const PlantType* find_plant_type(std::string_view name) {
  for (const PlantType& type : registry()) {
    if (type.name == name) return &type;
  }
  return nullptr;
}

}  // namespace maglev::config
