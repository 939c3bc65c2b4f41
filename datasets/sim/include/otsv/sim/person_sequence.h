#pragma once

// `otsv sim person`: a stereo sequence of the `person_follow` scenario (Sec. 4.5) with the
// person's ground truth in every frame, for open-loop evaluation of a person tracker
// (issue 6). The robot is driven by a perfect follower: it knows where the person is
// (ground truth) and keeps follow_distance_m behind, so the person stays in view.
//
// The folder (datasets/README.md, "Person sequences"):
//   run.json, frames.csv, frames/left/, frames/right/   a logged run (otsv/io/logged_run.h)
//   person.csv   header line, then one line per frame of frames.csv, in the same order:
//                the person's image boxes in the left and right images, distance, depth,
//                disparity, visible fraction, whether the face points at the camera, the
//                face box, and the person's position on the floor (PersonCsvColumns()).
// Both CSV files are appended line by line (one write(2) per complete line), so a killed
// run reads back up to its last complete frame; person.csv may then lack the last line of
// frames.csv, never the other way round. summary.json is written by the CLI.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "otsv/sim/person.h"
#include "otsv/sim/robot.h"

namespace otsv::sim {

// The perfect follower (ground truth): the command (v, omega) that keeps the robot
// `distance_m` from the torso of `person` with the person centred in view, from the
// person's position and velocity at t_s (feed-forward of its radial speed and bearing
// rate plus proportional terms), clamped to `limits`. It drives the recording robot of
// `otsv sim person`, and in `otsv eval person --sim --follower perfect` it measures what
// the robot's limits allow on a scenario, with no vision in the loop.
Eigen::Vector2d PerfectFollowCommand(const Person& person, double t_s, double dt_s, const Pose2& robot,
                                     double distance_m, const RobotOptions& limits);

struct PersonSequenceOptions {
  std::uint32_t seed = 1;
  int frames = 300;  // 10 s at 30 Hz
  // Which person of Sec. 4.5 by shirt: white is person 0, yellow 2, blue 3, textured 4,
  // background 5 (PersonFollowOptions::person).
  Shirt shirt = Shirt::kWhite;
  double speed_mps = 0.8;  // Sec. 4.5: 0.5 or 0.8
  int other_walkers = 3;
  int width_px = 320;
  int height_px = 240;
  double stereo_lag_frames = 0.0;  // 0..1, SessionOptions
  // The follower keeps this far from the person's torso (Sec. 4.5 has no figure; 1.5 m
  // keeps torso and head in the 45-degree view of person_follow).
  double follow_distance_m = 1.5;
  // The recording robot may go faster than the P3-AT (0.75 m/s, 30 deg/s) so that a
  // perfect follower keeps up with a 0.8 m/s walker turning corners; the closed-loop eval
  // of issue 6 uses the P3-AT's limits.
  RobotOptions robot = [] {
    RobotOptions r;
    r.max_speed_mps = 1.2;
    r.max_turn_radps = 90.0 * 3.14159265358979323846 / 180.0;
    return r;
  }();
  bool overwrite = false;
  std::ostream* progress = nullptr;  // "[i/N]" lines; null for none

  bool Check(std::string* error) const;
};

// PersonFollowOptions::person of a shirt.
int PersonFollowIndex(Shirt shirt);

struct PersonSequenceResult {
  int frames = 0;
  double duration_s = 0;
  int frames_visible = 0;   // the torso's centre inside the left image
  int frames_facing = 0;    // face towards the left camera
  double mean_distance_m = 0, max_distance_m = 0;
  double mean_disparity_px = 0;
  double path_length_m = 0;  // driven by the robot
  double render_fps = 0;     // camera images rendered per second of wall time
};

// Renders and writes the sequence into out_dir. Throws InputError for options failing
// Check() (the message names the option) or a folder already holding a run without
// overwrite.
PersonSequenceResult WritePersonSequence(const PersonSequenceOptions& options,
                                         const std::filesystem::path& out_dir);

inline constexpr std::string_view kPersonCsvName = "person.csv";
// t_ns, box_left_{x,y,w,h}_px, box_right_{x,y,w,h}_px, distance_m, depth_m, disparity_px,
// rig_disparity_px, visible_frac, visible_frac_right, facing_camera, face_left_{x,y,w,h}_px,
// person_x_m, person_y_m, person_heading_rad, person_speed_mps.
std::vector<std::string> PersonCsvColumns();

// One line of person.csv.
struct PersonCsvRow {
  std::int64_t t_ns = 0;
  cv::Rect2d box_left, box_right;  // (x, y) the top-left corner, pixels; empty: not in view
  double distance_m = 0, depth_m = 0;
  double disparity_px = 0;      // f * b / z of the torso centre (ideal rectified pair)
  double rig_disparity_px = 0;  // x_left - x_right of the torso centre through the rig
  double visible_frac = 0, visible_frac_right = 0;
  bool facing_camera = false;
  cv::Rect2d face_left;  // empty unless facing_camera
  double person_x_m = 0, person_y_m = 0, person_heading_rad = 0, person_speed_mps = 0;
};

// Reads person.csv. A last line without its '\n' (a cut-off write) is dropped; any other
// fault (a wrong header, a wrong field count, a value that is not a finite number, t_ns not
// increasing) throws InputError naming "person.csv:LINE" and the column.
std::vector<PersonCsvRow> ReadPersonCsv(const std::filesystem::path& path);

}  // namespace otsv::sim
