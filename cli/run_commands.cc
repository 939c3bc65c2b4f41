// otsv run teach|replay|follow|doors: the real-time runner (otsv/runner) on the simulator, a camera, a
// video, an image folder or a logged run, commanding the simulated robot, a robot over UDP
// or none.

#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "otsv/runner/modes.h"

namespace otsv::cli {
namespace {

struct RunFlags {
  runner::RunOptions options;
  std::string out, teach, camera, camera2, image_format = "png", variant = "combination", door_method = "ddmcmc_90",
              door_confidence = "score";
};

void AddCommonFlags(CLI::App* c, RunFlags* f) {
  runner::RunOptions& o = f->options;
  c->add_option("--out", f->out, "Folder of the recorded run (logged run, decisions, stats.json)")->required();
  c->add_flag("--overwrite", o.overwrite, "Replace a run already in --out");
  c->add_option("--sim", o.sim_scenario, "Source: the simulator in closed loop, this scenario (otsv sim list)");
  c->add_option("--seed", o.seed, "The scenario's seed")->capture_default_str();
  c->add_option("--sim-seed", o.sim_seed,
                "The session's seed (noise, light); default: teach and follow --seed, replay --seed + 1000 (the first trial "
                "of eval pathfollow)");
  c->add_flag("--lockstep", o.lockstep,
              "Simulator: step when the command for the last frame is out (deterministic) instead of in real time");
  c->add_option("--frames", o.max_frames, "Simulator: stop after this many frames (0: no limit of this kind)");
  c->add_option("--sim-camera", o.sim_camera, "Simulator camera: pinhole or wide")->capture_default_str();
  c->add_option("--camera", f->camera, "Source: a V4L2 camera (/dev/video0 or an index)");
  c->add_option("--camera2", f->camera2, "A second camera (stereo pair)");
  c->add_option("--video", o.video, "Source: a video file");
  c->add_option("--images", o.images, "Source: an image folder (file-name order)");
  c->add_option("--logged", o.logged, "Source: a logged run");
  c->add_option("--ros-image", o.ros.image_topics,
                "Source: a ROS sensor_msgs/Image topic; give it twice for a stereo pair (left, right). Needs a build "
                "with -DOTSV_WITH_ROS=ON and a ROS master (ROS_MASTER_URI)");
  c->add_flag("--fast", o.fast, "Logged run or image folder: as fast as processed, not at the recorded rate");
  c->add_option("--width", o.width_px, "Image width (simulator, camera request)")->capture_default_str();
  c->add_option("--height", o.height_px, "Image height")->capture_default_str();
  c->add_option("--rate", o.rate_hz, "Frame rate of cameras and image folders, Hz")->capture_default_str();
  c->add_option("--hfov", o.hfov_deg, "Nominal horizontal field of view of a real camera, degrees")->capture_default_str();
  c->add_option("--robot", o.robot,
                "sim, udp, ros (publish geometry_msgs/Twist, odometry from nav_msgs/Odometry) or none (default: sim "
                "with --sim, else none)")
      ->check(CLI::IsMember({"sim", "udp", "ros", "none"}));
  c->add_option("--udp-listen", o.udp.listen, "UDP: where odometry arrives (IPV4:PORT)")->capture_default_str();
  c->add_option("--udp-robot", o.udp.robot, "UDP: where commands go (IPV4:PORT)")->capture_default_str();
  c->add_option("--udp-deadline", o.udp.deadline_ms, "UDP: a command's deadline, ms")->capture_default_str();
  c->add_option("--ros-odom", o.ros.odom_topic, "ROS: the nav_msgs/Odometry topic")->capture_default_str();
  c->add_option("--ros-cmd-vel", o.ros.cmd_vel_topic, "ROS: the geometry_msgs/Twist topic commands go to")
      ->capture_default_str();
  c->add_option("--ros-node", o.ros.node_name, "ROS: the node's name")->capture_default_str();
  c->add_option("--frame-timeout", o.pipeline.frame_timeout_s, "Stop when no frame came for this long, s")
      ->capture_default_str();
  c->add_option("--odometry-timeout", o.pipeline.odometry_timeout_s, "UDP: stop on odometry older than this, s")
      ->capture_default_str();
  c->add_option("--watchdog-timeout", o.pipeline.watchdog_timeout_s, "Zero the command when control stalls this long, s")
      ->capture_default_str();
  c->add_option("--max-speed", o.pipeline.max_speed_mps, "Speed limit, m/s")->capture_default_str();
  c->add_option("--max-turn", o.pipeline.max_turn_radps, "Turn-rate limit, rad/s")->capture_default_str();
  c->add_option("--max-duration", o.pipeline.max_duration_s, "End the run after this long, s (0: no limit)")
      ->capture_default_str();
  c->add_option("--rt-priority", o.pipeline.realtime_priority,
                "SCHED_FIFO priority of the pipeline's threads (0: off; needs CAP_SYS_NICE)")
      ->capture_default_str();
  c->add_option("--stats-every", o.pipeline.stats_every_s,
                "Every this many seconds a line of the interval's figures (frames, drops, stops, latency quantiles) "
                "in stats_intervals.csv (0: off)")
      ->capture_default_str();
  c->add_option("--image-format", f->image_format, "Recorded frames: png (lossless) or jpg")
      ->check(CLI::IsMember({"png", "jpg"}))
      ->capture_default_str();
}

runner::RunOptions Resolve(RunFlags* f) {
  runner::RunOptions o = f->options;
  o.out = f->out;
  o.teach = f->teach;
  if (!f->camera.empty()) o.cameras.push_back(f->camera);
  if (!f->camera2.empty()) {
    if (f->camera.empty()) throw UsageError("--camera2 needs --camera");
    o.cameras.push_back(f->camera2);
  }
  o.image_extension = "." + f->image_format;
  o.replay_options.variant =
      f->variant == "vision_only" ? pathfollow::Variant::kVisionOnly : pathfollow::Variant::kCombination;
  o.door_detector = doors::DetectorOptionsFor(f->door_method, o.door_detector);
  SetDoorConfidence(f->door_confidence, &o.door_detector);
  o.pipeline.stop_signal = runner::InstallStopSignals();
  o.pipeline.progress = &std::cerr;
  std::string error;
  if (!o.Check(&error)) throw UsageError(error);
  return o;
}

int Report(const char* mode, const runner::RunResult& r) {
  std::cout << fmt::format("run {}: {} frames in {:.1f} s ({} processed, {} dropped), capture-to-command latency "
                           "p50 {:.2f} ms, p99 {:.2f} ms, {} stops; ended: {}\n",
                           mode, r.stats.frames_captured, r.stats.duration_s, r.stats.frames_processed,
                           r.stats.frames_dropped, runner::Quantile(r.stats.latency_ms, 0.5),
                           runner::Quantile(r.stats.latency_ms, 0.99), r.stats.stops.size(), r.stats.end_reason);
  if (r.final_truth) {
    std::cout << fmt::format("final true pose: x {:.3f} m, y {:.3f} m, theta {:.3f} rad\n", r.final_truth->x_m,
                             r.final_truth->y_m, r.final_truth->theta_rad);
  }
  if (r.teach_segments > 0) std::cout << fmt::format("teach.db: {} segments\n", r.teach_segments);
  if (std::string_view(mode) == "doors") {
    std::cout << fmt::format("doors tracked: {} (doors.csv)\n", r.doors_seen);
  }
  if (r.follow_truth) {
    const runner::RunResult::FollowTruth& t = *r.follow_truth;
    std::cout << fmt::format("person (truth): {} for {:.1f} s; in view {} of {} frames, distance mean {:.2f} m, max "
                             "{:.2f} m; robot drove {:.2f} m\n",
                             t.succeeded ? "followed" : "lost (" + t.failure + ")", t.time_followed_s,
                             t.frames_in_view, t.frames, t.mean_distance_m, t.max_distance_m, t.path_length_m);
  }
  std::cout << "wrote " << (r.out / "stats.json").string() << "\n";
  return 0;
}

}  // namespace

void AddRunCommands(CLI::App* app, CommandTable* table) {
  CLI::App* run = app->add_subcommand("run", "Run a pipeline live: simulator, camera, video, image folder or logged run");
  run->require_subcommand(0, 1);

  auto teach = std::make_shared<RunFlags>();
  CLI::App* t = run->add_subcommand(
      "teach", "Record a teach run while the operator drives (in the simulator: the scenario's teleop script) and "
               "build its teach.db");
  AddCommonFlags(t, teach.get());
  table->Add(t, [teach] { return Report("teach", runner::RunTeach(Resolve(teach.get()))); });

  auto replay = std::make_shared<RunFlags>();
  CLI::App* r = run->add_subcommand("replay", "Follow a taught path (funnel lane, Ch. 3), commanding the robot");
  AddCommonFlags(r, replay.get());
  r->add_option("--teach", replay->teach, "The teach run (a folder with teach.db) or the teach.db file")->required();
  r->add_option("--variant", replay->variant, "combination or vision_only")
      ->check(CLI::IsMember({"combination", "vision_only"}))
      ->capture_default_str();
  r->add_option("--laps", replay->options.laps,
                "Simulator: follow the path this many times, the robot put back at the start after each (soak runs)")
      ->capture_default_str();
  r->add_option("--start-offset-lateral", replay->options.start_lateral_m, "Simulator: start to the left, m");
  r->add_option("--start-offset-along", replay->options.start_along_m, "Simulator: start ahead, m");
  r->add_option("--start-offset-heading", replay->options.start_heading_deg, "Simulator: start turned left, degrees");
  table->Add(r, [replay] { return Report("replay", runner::RunReplay(Resolve(replay.get()))); });

  auto follow = std::make_shared<RunFlags>();
  CLI::App* f = run->add_subcommand(
      "follow", "Follow a person with BSFS (Ch. 4) on a stereo pair (--camera and --camera2, a logged stereo run, or "
                "--sim person_follow), commanding the robot by Eq. (4.5)");
  AddCommonFlags(f, follow.get());
  runner::RunOptions& fo = follow->options;
  f->add_option("--person", fo.person_follow.person,
                "Simulator: who walks (0, 1 white shirt, 2 yellow, 3 blue, 4 textured, 5 coloured like the walls)")
      ->capture_default_str();
  f->add_option("--person-speed", fo.person_follow.speed_mps, "Simulator: the walker's speed, m/s")->capture_default_str();
  f->add_option("--duration-s", fo.person_follow.duration_s, "Simulator: the run's length, simulated s")
      ->capture_default_str();
  f->add_option("--walkers", fo.person_follow.other_walkers, "Simulator: other people walking around")
      ->capture_default_str();
  f->add_flag("--init-from-truth", fo.init_from_truth,
              "Simulator: start BSFS from the person's true box in the first frame (as eval person --sim)");
  f->add_option("--follow-distance", fo.follow_criterion.follow_distance_m,
                "Simulator: the run fails when the person is farther than this for over 2 s, m")
      ->capture_default_str();
  f->add_option("--cascade", fo.bsfs.face.cascade_path, "Haar face cascade (Debian opencv-data)")->capture_default_str();
  table->Add(f, [follow] { return Report("follow", runner::RunFollow(Resolve(follow.get()))); });

  auto doors = std::make_shared<RunFlags>();
  CLI::App* d = run->add_subcommand(
      "doors", "Detect and track doors (Ch. 5, Sec. 5.8) on every camera; doors.csv lists each door tracked (in the "
               "simulator with its position on the floor from the camera's exact floor calibration)");
  AddCommonFlags(d, doors.get());
  d->add_option("--method", doors->door_method, "adaboost, mcmc, ddmcmc or ddmcmc_90 (the 90% early stop)")
      ->check(CLI::IsMember({"adaboost", "mcmc", "ddmcmc", "ddmcmc_90"}))
      ->capture_default_str();
  d->add_option("--weights", doors->options.door_weights, "Door weights JSON (otsv train doors); default: the shipped");
  d->add_option("--confidence", doors->door_confidence,
                "What MCMC and DDMCMC detections score: score (E), vote (the stumps) or verify (the weights' "
                "verifier)")
      ->capture_default_str();
  d->add_option("--min-vote", doors->options.door_detector.min_vote,
                "With --confidence vote or verify: track only detections voting at least this")
      ->capture_default_str();
  d->add_flag("--colour-edges", doors->options.door_scene.colour_edges,
              "Canny on the colour image, not the grey one (ours; more door edges, and more false ones)");
  d->add_option("--floor-calib", doors->options.floor_calibrations,
                "Floor calibration of each camera in order (otsv calib floor): doors.csv gets the doors' floor "
                "positions in its frame");
  d->add_option("--confirm-frames", doors->options.door_tracker.confirm_frames,
                "T: detections in a row before a door is tracked")
      ->capture_default_str();
  d->add_option("--max-missed", doors->options.door_tracker.max_missed_frames,
                "T: frames without a detection that end a door's tracking")
      ->capture_default_str();
  d->add_option("--start-offset-along", doors->options.start_along_m, "Simulator: start this far ahead, m");
  table->Add(d, [doors] { return Report("doors", runner::RunDoors(Resolve(doors.get()))); });
}

}  // namespace otsv::cli
