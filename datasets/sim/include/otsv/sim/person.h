#pragma once

// People and vehicles that move through a simulated world (issue 3; Ch. 4 and Sec. 3.4.2).
//
// Person: a walking figure made of boxes (torso, neck, head with a face on its front and
// hair on top and behind, arms with hands, legs with shoes). It walks a waypoint polyline
// at a given speed, its heading following the path (turning smoothly at corners), with
// optional stops where it stands still, possibly turned round to face where it came from
// (the follower, Sec. 4.5: "sometimes facing the robot and other times turning away").
// Legs and arms swing in phase with the distance walked: one step per step length, which
// grows with speed, so the swing frequency follows the walking speed; standing, they hang
// still. The hips drop as the legs spread, so the feet stay on the floor.
//
// Van: a box vehicle (body, windscreen and side windows, four wheels) driving a straight
// line at constant speed.
//
// YieldingWalker: a Person who steps round the robot rather than walk through it (a
// ReactiveActor, otsv/sim/world.h; person_follow's other walkers).
//
// Person and Van are Actors (otsv/sim/world.h): deterministic in t_s, textured by World::textures
// names that the scenario must define (AddPersonTextures makes a set for one person).
//
// Ground truth (PersonTruthAt): where the person is, its heading, and what a camera sees of
// it: the image box of the body (its box corners projected and clipped to the image), the
// fraction of that box inside the image, the face box, distance, depth and the stereo
// disparity f * b / z expected of the person (Sec. 4.2).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/types.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "otsv/sim/scenario.h"
#include "otsv/sim/world.h"

namespace otsv::sim {

class SimCamera;

// The shirts of Sec. 4.5 ("white, white, yellow, blue, and textured") plus one coloured
// like the background (Fig. 4.7: "an untextured shirt that is the same color as the
// background").
enum class Shirt { kWhite, kYellow, kBlue, kTextured, kBackground };
// "white", "yellow", "blue", "textured", "background".
std::string_view ToString(Shirt shirt);
std::optional<Shirt> ShirtFromString(std::string_view name);

// A corner of a person's path. After reaching it the person stands for stop_s seconds;
// with turn_round, it turns to face back along the segment it came by for the stop (and
// then turns on along the path).
struct PathWaypoint {
  double x_m = 0, y_m = 0;
  double stop_s = 0;
  bool turn_round = false;
};

// The World::textures names a person's parts are drawn with.
struct PersonTextures {
  std::string shirt = "shirt";
  std::string trousers = "trousers";
  std::string skin = "skin";
  std::string face = "face";
  std::string hair = "hair";
  std::string shoes = "shoes";
};

struct PersonOptions {
  // At least two waypoints, no two consecutive ones closer than 1 cm. The person starts at
  // the first, facing the second (or, with turn_round on the first, facing away from it).
  std::vector<PathWaypoint> path;
  double speed_mps = 0.8;  // Sec. 4.5: "approximately 0.5 m/s" and "0.8 m/s"
  // Standing at the first waypoint until then.
  double start_s = 0.0;
  // Walk the path again and again, from its last waypoint straight back to its first;
  // off: stand at the last waypoint once there.
  bool loop = false;
  // Body size: height to the top of the head (the parts scale with it) and girth.
  double height_m = 1.75;
  double shoulder_width_m = 0.40;
  PersonTextures textures;

  bool Check(std::string* error) const;
};

// Where the person is at a time and what its limbs do.
struct PersonState {
  double x_m = 0, y_m = 0;
  double heading_rad = 0;  // which way the body (and face) points
  double speed_mps = 0;    // along the path; 0 while standing
  double leg_swing_rad = 0;  // the left leg's forward swing (the right one's is minus it)
  bool walking = false;
};

// The image of a person in one camera.
struct PersonView {
  // The body's box corners projected and clipped to the image, in pixels ((x, y) the top
  // left corner of the top-left pixel covered, so a box (0, 0, W, H) is the whole image).
  // Empty (0 size) when nothing is in the image.
  cv::Rect2d box;
  // Area of the clipped box over the area of the unclipped one (0 when the person is
  // behind the camera; corners behind the camera count the box as partly out of view).
  // Occlusion by other things in the world is not modelled.
  double visible_frac = 0;
  // The face's square (on the head's front), projected and clipped; empty when the face
  // points away from the camera or is out of the image.
  cv::Rect2d face_box;
  // The face turned towards the camera: the angle between the head's forward direction
  // and the direction to the camera is under 45 degrees.
  bool facing_camera = false;
  // The torso's centre is in front of the camera and inside the image.
  bool torso_in_image = false;
  double distance_m = 0;  // camera centre to the torso's centre
  double depth_m = 0;     // the torso centre's z in the camera frame
};

class Person : public Actor {
 public:
  // Throws InputError for options that fail Check().
  explicit Person(PersonOptions options);

  void QuadsAt(double t_s, std::vector<WorldQuad>* quads) const override;
  PersonState StateAt(double t_s) const;
  // The corners of every part of the body at t_s (8 per box), world frame.
  std::vector<Eigen::Vector3d> CornersAt(double t_s) const;
  // The centre of the torso, and the face's four corners (top left, top right, bottom
  // right, bottom left as seen from the front), world frame.
  Eigen::Vector3d TorsoCentreAt(double t_s) const;
  std::array<Eigen::Vector3d, 4> FaceCornersAt(double t_s) const;

  // The duration of one pass along the path (walking and stops), from start_s.
  double pass_duration_s() const { return pass_s_; }
  double path_length_m() const { return path_m_; }
  // The step length used at the configured speed (one leg's stride is two steps).
  double step_length_m() const { return step_m_; }
  const PersonOptions& options() const { return options_; }

 private:
  struct Part;
  void Pose(double t_s, std::vector<Part>* parts) const;

  PersonOptions options_;
  // The timeline of one pass: walking legs and stops, in order.
  struct Leg {
    double t0_s, t1_s;         // from start_s
    Eigen::Vector2d from, to;  // equal for a stop
    double heading_rad;        // of a walking leg; a stop's: the facing while standing
    double s0_m;               // distance walked at t0_s
    bool stop;
  };
  std::vector<Leg> legs_;
  double pass_s_ = 0, path_m_ = 0, step_m_ = 0;
};

// A walker who gives way to the robot (ours): people walking about a hall step round a
// robot, where a scripted path alone would walk them through it and put its cameras inside
// a body for a second (seen in person_follow before this). Each step the walker heads for
// its scripted position, at most return_mps faster than its own pace; a step that would
// bring it within clearance_m of the robot's centre goes round the robot instead (along
// that circle, on the side the step leans to; it waits where its scripted place itself is
// that near), and a robot that comes at it pushes it out to the circle. So no walker is
// ever within clearance_m of the robot; one whose path runs through the robot walks round
// it, falls behind its script by the detour and catches up.
// The followed person of person_follow is not one: its truth is its script's.
class YieldingWalker : public ReactiveActor {
 public:
  // Throws InputError for a null person, or clearance_m or return_mps not > 0.
  explicit YieldingWalker(std::shared_ptr<const Person> person, double clearance_m = 0.8,
                          double return_mps = 0.3);

  void QuadsAt(double t_s, std::vector<WorldQuad>* quads) const override;
  void Advance(double t_s, const Eigen::Vector2d& robot_xy_m) override;
  std::shared_ptr<ReactiveActor> Fresh() const override;

  // Where the walker stands at session time t_s: the script's position plus the offset
  // (within the last step, between the offsets at its ends; zero before any Advance).
  Eigen::Vector2d PositionAt(double t_s) const;
  Eigen::Vector2d OffsetAt(double t_s) const;
  const Person& person() const { return *person_; }

 private:
  std::shared_ptr<const Person> person_;
  double clearance_m_, return_mps_;
  // The session's time and the offset at the last Advance and the one before.
  double t_s_ = 0, prev_t_s_ = 0;
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero(), prev_offset_ = Eigen::Vector2d::Zero();
};

// The image of a person as `camera` sees it from world_from_camera at t_s.
PersonView ViewPerson(const Person& person, double t_s, const SimCamera& camera,
                      const Eigen::Isometry3d& world_from_camera);

// Ground truth of a person for a stereo pair: the left and right views, the ideal
// disparity f * b / z (fx of the left camera, b the rig's baseline, z the torso centre's
// depth in the left camera; Sec. 4.2), and the disparity the misaligned rig actually
// gives: the torso centre's x in the left image minus its x in the right one. With an
// unsynchronised pair (SessionOptions::stereo_lag_frames) the right camera sees the person
// right_lag_s earlier.
struct PersonTruth {
  double t_s = 0;
  PersonState state;
  PersonView left, right;
  double disparity_px = 0;
  double rig_disparity_px = 0;
};

PersonTruth PersonTruthAt(const Person& person, double t_s, const SimCamera& left,
                          const Eigen::Isometry3d& world_from_left, const SimCamera& right,
                          const Eigen::Isometry3d& world_from_right, double baseline_m,
                          double right_lag_s = 0.0);

// Whether a robot is following the person, from the ground truth of each frame (ours;
// Sec. 4.5 gives no rule): it fails once the person's torso has been out of the left image,
// or the person farther than follow_distance_m, for more than lost_timeout_s at a time.
// `otsv eval person --sim` and `otsv run follow --sim` judge their trials by it.
struct FollowCriterion {
  double follow_distance_m = 4.0;
  double lost_timeout_s = 2.0;

  bool Check(std::string* error) const;
};

class FollowJudge {
 public:
  explicit FollowJudge(const FollowCriterion& criterion) : criterion_(criterion) {}
  // The truth of the next frame, dt_s after the previous one. Frames after a failure are
  // ignored.
  void Add(const PersonTruth& truth, double dt_s);

  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }  // "out of view", "too far" or ""
  // Until the failure (its start: the frame lost_timeout_s before it was declared), else
  // to the last frame.
  double time_followed_s() const { return time_followed_s_; }
  int frames() const { return frames_; }
  int frames_in_view() const { return frames_in_view_; }
  double mean_distance_m() const { return frames_ > 0 ? distance_sum_m_ / frames_ : 0.0; }
  double max_distance_m() const { return max_distance_m_; }

 private:
  FollowCriterion criterion_;
  std::string failure_;
  double time_followed_s_ = 0, out_of_view_s_ = 0, too_far_s_ = 0;
  double distance_sum_m_ = 0, max_distance_m_ = 0;
  int frames_ = 0, frames_in_view_ = 0;
};

// Adds the textures of one person to a world under names "<prefix>shirt", ... and returns
// those names. The shirt is cloth for kTextured, near-flat plaster tinted white, yellow or
// blue for the plain ones, and plaster tinted `background_bgr` for kBackground; trousers,
// skin, face and hair vary with the seed.
PersonTextures AddPersonTextures(World* world, const std::string& prefix, Shirt shirt,
                                 std::uint32_t seed,
                                 const cv::Scalar& background_bgr = cv::Scalar(-1, -1, -1));

struct VanOptions {
  Eigen::Vector2d from_m{0, 0}, to_m{10, 0};
  double speed_mps = 5.0;
  double start_s = 0.0;  // parked at from_m until then; parked at to_m once there
  double length_m = 4.8, width_m = 1.9, height_m = 2.2;
  std::string body_texture = "van_body";
  std::string window_texture = "van_window";
  std::string tyre_texture = "van_tyre";

  bool Check(std::string* error) const;
};

class Van : public Actor {
 public:
  explicit Van(VanOptions options);  // throws InputError for options failing Check()
  void QuadsAt(double t_s, std::vector<WorldQuad>* quads) const override;
  Eigen::Vector2d PositionAt(double t_s) const;
  std::vector<Eigen::Vector3d> CornersAt(double t_s) const;
  const VanOptions& options() const { return options_; }

 private:
  VanOptions options_;
};

// Adds the van's textures (white paint, dark glass, tyres) to a world.
void AddVanTextures(World* world, std::uint32_t seed, const VanOptions& van = {});

// ---------------------------------------------------------------------------------------
// The `person_follow` scenario (Sec. 4.5): an open hall where one person walks a
// serpentine path for minutes among other walkers, and the robot starts behind them.

struct PersonFollowOptions {
  // Which of the people of Sec. 4.5: 0, 1 white shirts, 2 yellow, 3 blue, 4 textured, and
  // 5 a plain shirt coloured like the hall's walls. They differ in build and in how often
  // they turn round to face the robot ("some of the people always faced the robot, some
  // rarely ..., and others ... occasionally"): 0 and 3 often, 2 and 4 occasionally, 1 and
  // 5 rarely.
  int person = 0;
  double speed_mps = 0.8;     // Sec. 4.5: 0.5 or 0.8
  double duration_s = 300.0;  // "approximately five minutes"
  int other_walkers = 3;      // "other people walking around"
  // They step round the robot (YieldingWalker); off: they walk their paths whatever it
  // does, through it if it is in the way (as before 2026-12-22).
  bool walkers_yield = true;
  // Robot start: this far behind the person, along the first leg of its path.
  double start_behind_m = 1.75;

  bool Check(std::string* error) const;
};

inline constexpr int kPersonFollowPeople = 6;
// The shirt of person i of PersonFollowOptions.
Shirt PersonFollowShirt(int person);

struct PersonFollowScenario {
  Scenario scenario;
  // The person to follow (also scenario.world.actors' only one; the other walkers are
  // YieldingWalkers in scenario.world.reactive_actors).
  std::shared_ptr<const Person> person;
};

// Throws InputError for options failing Check().
PersonFollowScenario MakePersonFollowScenario(const PersonFollowOptions& options,
                                              std::uint32_t seed);

}  // namespace otsv::sim
