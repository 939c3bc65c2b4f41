#pragma once

// Named, seeded simulator scenarios: a world, where the robot starts, how its cameras are
// mounted, and the teleoperation script that drives a teach run. `otsv sim list` prints
// them (the README has a table). The builders live in scenario*.cc and are registered in
// scenario.cc. The door database (`otsv sim doors-db`, otsv/sim/door_db.h) is a generator of
// single images rather than a scenario.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "otsv/sim/robot.h"
#include "otsv/sim/sensor.h"
#include "otsv/sim/world.h"

namespace otsv::sim {

// One leg of a teleoperation script: drive towards (x_m, y_m) at speed_mps.
struct TeleopWaypoint {
  double x_m = 0, y_m = 0;
  double speed_mps = 0.5;
};

// A named camera on the robot, for scenarios with other cameras than one looking forward.
struct ScenarioCamera {
  std::string name;  // as io::CameraInfo::name
  CameraMount mount;
};

struct Scenario {
  std::string name;
  std::string description;
  World world;
  Pose2 start;
  // The cameras: empty means one, "front", at `mount`; a stereo session puts its pair
  // across `mount` (otsv/sim/session.h).
  CameraMount mount = DefaultCameraMount();
  std::vector<ScenarioCamera> cameras;
  double hfov_deg = 60.0;  // of each pinhole camera
  SensorOptions sensor;    // what the webcam does to the rendered image
  // What a replay sees instead of `sensor`, where the scenario changes the light between
  // teach and replay (`lighting`); none: the same as `sensor`.
  std::optional<SensorOptions> replay_sensor;
  double rate_hz = 30.0;
  std::vector<TeleopWaypoint> teleop;
};

// The names of the built scenarios, in the order `otsv sim list` prints them.
std::vector<std::string> ScenarioNames();

// Whether MakeScenario takes `name`: a built scenario's name or a path ending in ".json"
// (whether that file exists and parses is MakeScenario's to say).
bool IsScenarioName(const std::string& name);

// Builds a scenario; the seed varies its textures and small placement details. A name
// ending in ".json" is a scenario file (ReadScenarioFile). Throws InputError naming the
// scenario when there is none of that name.
Scenario MakeScenario(const std::string& name, std::uint32_t seed);

// A scenario file: a world file (otsv/sim/world.h) with a "scenario" section,
//
//   "scenario": {"start": [x_m, y_m, theta_deg], "teleop": [[x_m, y_m, speed_mps], ...],
//                "name": "...", "description": "...", "hfov_deg": 60, "rate_hz": 30,
//                "camera": {"x_m": 0, "y_m": 0, "height_m": 0.3, "roll_deg": 0,
//                           "pitch_deg": 0, "yaw_deg": 0},
//                "noise_sigma": 0, "auto_gain_time_constant_s": 0, "jpeg_quality": 0}
//
// (only start and teleop required; the name defaults to the file's stem). Errors as for
// world files, naming the key.
Scenario ParseScenarioFile(const std::string& json_text, const std::filesystem::path& source,
                           std::uint32_t seed = 1);
Scenario ReadScenarioFile(const std::filesystem::path& path, std::uint32_t seed = 1);

// Follows a teleoperation script as an operator would: turn towards the next waypoint
// (proportionally, at most the robot's turn rate), slow down in turns, and move on when
// within reach_m of it. Returns (v_mps, omega_radps); zero once the script is done.
class TeleopDriver {
 public:
  explicit TeleopDriver(std::vector<TeleopWaypoint> script, double reach_m = 0.25);
  Eigen::Vector2d Command(const Pose2& pose, const RobotOptions& limits);
  bool done() const { return next_ >= script_.size(); }

 private:
  std::vector<TeleopWaypoint> script_;
  double reach_m_;
  std::size_t next_ = 0;
};

}  // namespace otsv::sim
