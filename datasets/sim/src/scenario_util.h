#pragma once

// Building blocks shared by the scenario builders (scenario*.cc); private to the simulator.

#include <Eigen/Core>

#include <random>

#include "otsv/sim/scenario.h"
#include "otsv/sim/world.h"

namespace otsv::sim::detail {

inline WorldQuad Wall(double x0, double y0, double x1, double y1, double height_m, const char* texture,
               double tile_m) {
  WorldQuad q;
  q.corners_m = {Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y1, 0),
                 Eigen::Vector3d(x1, y1, height_m), Eigen::Vector3d(x0, y0, height_m)};
  q.texture = texture;
  q.tile_m = tile_m;
  return q;
}

inline void AddBox(World* w, double x, double y, double sx, double sy, double sz, double yaw_rad,
            const char* texture) {
  WorldQuad surface;
  surface.texture = texture;
  surface.tile_m = 0.5;
  surface.shade = 0.9f;
  AddBoxFaces({x, y, 0.5 * sz}, {sx, sy, sz}, yaw_rad, surface, &w->quads);
}

// Scenario builders defined in their own files (registered in scenario.cc's kScenarios).
// scenario_corridor_doors.cc: the corridor of Sec. 5.9 with 25 doors (otsv/sim/door.h).
Scenario MakeCorridorDoors(std::uint32_t seed);

// scenario_people.cc: people and vehicles (Sec. 3.4.2, Sec. 4.5).
Scenario MakeOccluders(std::uint32_t seed);
Scenario MakePersonFollow(std::uint32_t seed);

// scenario_outdoor.cc: the outdoor scenarios (parking lot, rough terrain, ramp, lighting).
Scenario MakeParking(std::uint32_t seed);
Scenario MakeRough(std::uint32_t seed);
Scenario MakeRamp(std::uint32_t seed);
Scenario MakeLighting(std::uint32_t seed);

}  // namespace otsv::sim::detail
