#include "otsv/runner/modes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/doors/floor_calibration.h"
#include "otsv/doors/default_weights.h"
#include "otsv/doors/weights.h"
#include "otsv/io/teach_db.h"
#include "otsv/runner/sim_link.h"
#include "otsv/sim/door.h"
#include "otsv/sim/person.h"

namespace otsv::runner {
namespace fs = std::filesystem;
namespace {

enum class Mode { kTeach, kReplay, kFollow, kDoors };

struct Assembly {
  std::unique_ptr<Source> source;
  SimSource* sim = nullptr;
  std::unique_ptr<RobotLink> link;
  std::uint32_t session_seed = 0;
  std::shared_ptr<const sim::Person> person;  // follow in the simulator: who is followed
  double stereo_baseline_m = 0.0;
};

// The replay start: the scenario's, offset along and across its heading (as
// `eval pathfollow --start-offset-*`).
Pose2 OffsetStart(const Pose2& start, const RunOptions& o) {
  const double c = std::cos(start.theta_rad), s = std::sin(start.theta_rad);
  return {start.x_m + c * o.start_along_m - s * o.start_lateral_m,
          start.y_m + s * o.start_along_m + c * o.start_lateral_m,
          start.theta_rad + o.start_heading_deg * std::numbers::pi / 180.0};
}

// The ROS node's options with the run's nominal camera (--hfov, --rate).
RosOptions RosOptionsOf(const RunOptions& o) {
  RosOptions r = o.ros;
  r.hfov_deg = o.hfov_deg;
  r.rate_hz = o.rate_hz;
  return r;
}

// on_frame: see SimSourceOptions (simulator sources only).
Assembly Assemble(const RunOptions& o, Mode mode, int max_frames,
                  std::function<void(const sim::SimSession&)> on_frame = nullptr) {
  const Clock* clock = &DefaultClock();
  // Teaching and door detection are driven by the operator (the scenario's teleop script).
  const bool teach = mode == Mode::kTeach || mode == Mode::kDoors;
  Assembly a;
  if (!o.sim_scenario.empty()) {
    sim::Scenario scenario;
    if (mode == Mode::kFollow) {
      // As `eval person --sim`'s trials: the scenario and the session share the seed.
      sim::PersonFollowScenario scene = sim::MakePersonFollowScenario(o.person_follow, o.seed);
      scenario = std::move(scene.scenario);
      a.person = scene.person;
      // As `eval person --sim`: frames 0 .. duration / dt.
      if (max_frames == 0) max_frames = static_cast<int>(std::lround(o.person_follow.duration_s * scenario.rate_hz)) + 1;
    } else {
      scenario = sim::MakeScenario(o.sim_scenario, o.seed);
    }
    sim::SessionOptions so;
    const std::uint32_t default_seed = mode == Mode::kReplay ? o.seed + 1000u : o.seed;
    a.session_seed = o.sim_seed >= 0 ? static_cast<std::uint32_t>(o.sim_seed) : default_seed;
    so.seed = a.session_seed;
    so.camera = o.sim_camera;
    so.width_px = o.width_px;
    so.height_px = o.height_px;
    so.replay = mode == Mode::kReplay;
    so.stereo = mode == Mode::kFollow;
    a.stereo_baseline_m = so.stereo_baseline_m;
    if (mode == Mode::kReplay || mode == Mode::kDoors) so.start = OffsetStart(scenario.start, o);
    SimSourceOptions sso;
    sso.lockstep = o.lockstep;
    sso.teleop = teach;
    sso.max_frames = max_frames;
    sso.on_frame = std::move(on_frame);
    auto sim = std::make_unique<SimSource>(std::move(scenario), so, sso, clock);
    a.sim = sim.get();
    a.source = std::move(sim);
  } else if (!o.logged.empty()) {
    a.source = MakeLoggedRunSource(o.logged, o.fast, clock);
  } else if (!o.images.empty()) {
    a.source = MakeImageFolderSource(o.images, o.rate_hz, o.fast, o.hfov_deg, clock);
  } else if (!o.ros.image_topics.empty()) {
    a.source = MakeRosImageSource(RosOptionsOf(o), clock);
  } else {
    VideoSourceOptions vo;
    vo.is_file = !o.video.empty();
    vo.devices = vo.is_file ? std::vector<std::string>{o.video} : o.cameras;
    vo.width_px = o.width_px;
    vo.height_px = o.height_px;
    vo.rate_hz = o.rate_hz;
    vo.hfov_deg = o.hfov_deg;
    a.source = MakeVideoSource(vo, clock);
  }
  const std::string robot = o.robot.empty() ? (a.sim != nullptr ? "sim" : "none") : o.robot;
  if (robot == "sim") {
    a.link = std::make_unique<SimRobotLink>(a.sim);
  } else if (robot == "udp") {
    a.link = std::make_unique<UdpRobotLink>(o.udp, clock);
  } else if (robot == "ros") {
    a.link = MakeRosRobotLink(RosOptionsOf(o), clock);
  } else {
    a.link = std::make_unique<NullRobotLink>();
  }
  return a;
}

nlohmann::json Config(const RunOptions& o, const std::string& mode, const Assembly& a) {
  nlohmann::json c = {{"mode", mode},
                      {"robot", a.link->Name()},
                      {"frame_timeout_s", o.pipeline.frame_timeout_s},
                      {"watchdog_timeout_s", o.pipeline.watchdog_timeout_s},
                      {"max_speed_mps", o.pipeline.max_speed_mps},
                      {"max_turn_radps", o.pipeline.max_turn_radps},
                      {"width_px", o.width_px},
                      {"height_px", o.height_px}};
  if (a.sim != nullptr) {
    c["sim"] = {{"scenario", o.sim_scenario},
                {"seed", o.seed},
                {"session_seed", a.session_seed},
                {"lockstep", o.lockstep},
                {"rate_hz", a.sim->session().scenario().rate_hz},
                {"camera", o.sim_camera}};
  } else {
    c["source"] = !o.logged.empty()              ? o.logged
                  : !o.images.empty()            ? o.images
                  : !o.video.empty()             ? o.video
                  : !o.ros.image_topics.empty() ? "ros:" + fmt::format("{}", fmt::join(o.ros.image_topics, ","))
                                                 : fmt::format("{}", fmt::join(o.cameras, ","));
  }
  if (!o.teach.empty()) c["teach"] = o.teach.string();
  return c;
}

// extra: more top-level members of stats.json.
RunResult Finish(const RunOptions& o, const Assembly& a, const std::string& mode, RunStats stats,
                 const nlohmann::json& extra = nlohmann::json::object()) {
  RunResult result;
  result.out = o.out;
  nlohmann::json j = stats.ToJson();
  for (const auto& [key, value] : extra.items()) j[key] = value;
  j["config"] = Config(o, mode, a);
  if (a.sim != nullptr) {
    const Pose2 truth = a.sim->session().frame().truth;
    result.final_truth = truth;
    j["final_truth"] = {{"x_m", truth.x_m}, {"y_m", truth.y_m}, {"theta_rad", truth.theta_rad}};
  }
  WriteFileAtomic(o.out / "stats.json", j.dump(2) + "\n");
  result.stats = std::move(stats);
  return result;
}

// `run replay --laps N`: when the follower reaches the end of the path and laps remain, the
// simulator starts the route again and the follower the path; frames of the old lap still
// in flight get a zero command.
class LapsCapability : public Capability {
 public:
  LapsCapability(PathFollowCapability* follower, SimSource* sim, int laps)
      : follower_(follower), sim_(sim), laps_(laps) {}
  std::string Name() const override { return follower_->Name(); }
  std::vector<std::string> DetailColumns() const override { return follower_->DetailColumns(); }
  Decision Process(const Frame& frame) override {
    if (waiting_) {
      if (sim_->lap() < lap_ - 1 || frame.t_s < sim_->lap_start_t_s()) {
        Decision d;
        d.state = "lap";
        d.saw = fmt::format("a frame of lap {}", lap_);
        d.why = fmt::format("lap {} of {} done; waiting for the robot at the start", lap_, laps_);
        return d;
      }
      waiting_ = false;
      follower_->Restart();
    }
    Decision d = follower_->Process(frame);
    if (d.finished && lap_ < laps_) {
      d.finished = false;
      d.v_mps = d.omega_radps = 0.0;
      d.state = "lap";
      d.why = fmt::format("lap {} of {} done: {}", lap_, laps_, d.why);
      ++lap_;
      waiting_ = true;
      sim_->RestartLap();
    }
    return d;
  }

 private:
  PathFollowCapability* follower_;
  SimSource* sim_;
  int laps_;
  int lap_ = 1;  // 1-based, the lap being driven (or, while waiting_, the next one)
  bool waiting_ = false;
};

RecorderOptions MakeRecorderOptions(const RunOptions& o) {
  RecorderOptions ro;
  ro.overwrite = o.overwrite;
  ro.image_extension = o.image_extension;
  ro.wait_when_full = !o.sim_scenario.empty() && o.lockstep;
  ro.interval_stats = o.pipeline.stats_every_s > 0;
  return ro;
}

}  // namespace

bool RunOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  const int sources = !sim_scenario.empty() + !cameras.empty() + !video.empty() + !images.empty() + !logged.empty() +
                      !ros.image_topics.empty();
  if (sources != 1) return fail("give exactly one source: --sim, --camera, --video, --images, --logged or --ros-image");
  if (cameras.size() > 2) return fail("at most two cameras (--camera, --camera2)");
  if (!robot.empty() && robot != "sim" && robot != "udp" && robot != "ros" && robot != "none") {
    return fail("--robot must be sim, udp, ros or none");
  }
  const bool uses_ros = robot == "ros" || !ros.image_topics.empty();
  if (uses_ros && !RosAvailable()) {
    return fail("--ros-image and --robot ros need a build with the ROS node (cmake -DOTSV_WITH_ROS=ON)");
  }
  if (uses_ros && !ros.Check(error)) return false;
  if (robot == "sim" && sim_scenario.empty()) return fail("--robot sim needs --sim SCENARIO");
  if (!sim_scenario.empty() && (robot == "udp" || robot == "ros" || robot == "none")) {
    return fail("the simulator is its own robot: --robot sim (or leave --robot out)");
  }
  if (out.empty()) return fail("--out is required");
  if (max_frames < 0) return fail("--frames must be >= 0");
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) return fail("--width/--height must be 16..4096");
  if (!(rate_hz > 0 && rate_hz <= 1000)) return fail("--rate must be in (0, 1000] Hz");
  if (!(hfov_deg > 1 && hfov_deg < 179)) return fail("--hfov must be in (1, 179) degrees");
  if (robot == "udp") {
    // Bad addresses are bad options (a usage error), found before anything starts.
    try {
      ParseHostPort(udp.listen, "--udp-listen");
      ParseHostPort(udp.robot, "--udp-robot");
    } catch (const InputError& e) {
      return fail(e.what());
    }
    if (udp.deadline_ms < 1 || udp.deadline_ms > 10000) return fail("--udp-deadline: must be 1..10000 ms");
  }
  if (laps < 1) return fail("--laps must be >= 1");
  if (laps > 1 && sim_scenario.empty()) return fail("--laps needs the simulator (--sim)");
  if (!std::isfinite(start_lateral_m) || !std::isfinite(start_along_m) || !std::isfinite(start_heading_deg)) {
    return fail("start offsets must be finite");
  }
  return pipeline.Check(error) && teach_options.Check(error) && replay_options.Check(error) && bsfs.Check(error) &&
         person_follow.Check(error) && follow_criterion.Check(error);
}

RunResult RunTeach(const RunOptions& o) {
  std::string error;
  if (!o.Check(&error)) throw InputError("run teach: " + error);
  Assembly a = Assemble(o, Mode::kTeach, o.max_frames);
  PipelineOptions po = o.pipeline;
  po.wall_clock_safety = !a.sim || !o.lockstep;
  const io::RunInfo info = a.source->Info();
  TeachCapability teach(o.teach_options, info.cameras.at(0), info.rate_hz);
  Recorder recorder(o.out, info, teach.DetailColumns(), MakeRecorderOptions(o));
  Pipeline pipeline(a.source.get(), &teach, a.link.get(), &recorder, &DefaultClock(), po);
  RunStats stats = pipeline.Run();
  std::optional<io::TeachDatabase> db;
  std::string teach_error;
  try {
    db = teach.Finish(a.sim != nullptr ? "sim:" + o.sim_scenario : o.out.string());
  } catch (const InputError& e) {
    teach_error = e.what();  // the recording and stats.json are still written
  }
  if (!db) {
    const std::int64_t recorded = stats.frames_recorded;
    Finish(o, a, "teach", std::move(stats));
    throw InputError(o.out / "teach.db",
                     fmt::format("not written: {} ({} frames recorded)", teach_error, recorded));
  }
  io::WriteTeachDatabase(o.out / "teach.db", *db);
  RunResult result = Finish(o, a, "teach", std::move(stats));
  result.teach_segments = static_cast<int>(db->segments.size());
  return result;
}

RunResult RunReplay(const RunOptions& o) {
  std::string error;
  if (!o.Check(&error)) throw InputError("run replay: " + error);
  if (o.teach.empty()) throw InputError("run replay: --teach is required");
  const fs::path db_path = fs::is_directory(o.teach) ? o.teach / "teach.db" : o.teach;
  const io::TeachDatabase db = io::ReadTeachDatabase(db_path);
  if (db.segments.empty()) throw InputError(db_path, "the teach database has no segment");
  // As `eval pathfollow`: a replay may take twice the teach run's frames and 10 s more.
  const int teach_frames = static_cast<int>(db.segments.back().last_frame + 1);
  const double rate = db.rate_hz > 0 ? db.rate_hz : o.rate_hz;
  const double lap_frames = 2.0 * teach_frames + 10.0 * rate;
  Assembly a = Assemble(o, Mode::kReplay,
                        o.max_frames > 0 ? o.max_frames : static_cast<int>(std::min(2e9, o.laps * lap_frames)));
  const io::RunInfo info = a.source->Info();
  const io::CameraInfo& cam = info.cameras.at(0);
  if (cam.width_px != db.width_px || cam.height_px != db.height_px) {
    throw InputError(db_path, fmt::format("taught at {}x{}, but camera '{}' gives {}x{}", db.width_px, db.height_px,
                                          cam.name, cam.width_px, cam.height_px));
  }
  pathfollow::ReplayOptions ro = o.replay_options;
  if (a.sim != nullptr) ro.seed = a.session_seed;  // as eval pathfollow's trials
  PathFollowCapability follower(&db, ro);
  LapsCapability laps(&follower, a.sim, o.laps);
  Capability* capability = o.laps > 1 ? static_cast<Capability*>(&laps) : &follower;
  Recorder recorder(o.out, info, follower.DetailColumns(), MakeRecorderOptions(o));
  PipelineOptions po = o.pipeline;
  po.wall_clock_safety = !a.sim || !o.lockstep;
  Pipeline pipeline(a.source.get(), capability, a.link.get(), &recorder, &DefaultClock(), po);
  return Finish(o, a, "replay", pipeline.Run());
}

RunResult RunFollow(const RunOptions& o) {
  std::string error;
  if (!o.Check(&error)) throw InputError("run follow: " + error);
  if (!o.sim_scenario.empty() && o.sim_scenario != "person_follow") {
    throw InputError("run follow: --sim: only person_follow has a person to follow");
  }
  if (o.init_from_truth && o.sim_scenario.empty()) throw InputError("run follow: --init-from-truth needs --sim");
  // In the simulator the run is judged against the truth of every frame, on the capture
  // thread; read only after the pipeline has ended.
  sim::FollowJudge judge(o.follow_criterion);
  const sim::Person* person = nullptr;  // set before the first frame is rendered
  double baseline_m = 0.0;
  auto truth_of = [&](const sim::SimSession& session) {
    return sim::PersonTruthAt(*person, session.frame().t_s, session.camera(0), session.WorldFromCamera(0),
                              session.camera(1), session.WorldFromCamera(1), baseline_m);
  };
  auto on_frame = [&](const sim::SimSession& session) { judge.Add(truth_of(session), session.dt_s()); };
  Assembly a = Assemble(o, Mode::kFollow, o.max_frames, on_frame);
  person = a.person.get();
  baseline_m = a.stereo_baseline_m;
  const io::RunInfo info = a.source->Info();
  if (info.cameras.size() < 2) {
    throw InputError(fmt::format("run follow: BSFS needs a stereo pair, the source gives {} camera(s) (--camera and "
                                 "--camera2, or a logged run of two cameras)",
                                 info.cameras.size()));
  }
  std::optional<cv::Rect2d> initial_box;
  if (o.init_from_truth) {
    initial_box = truth_of(a.sim->session()).left.box;
  }
  // BSFS with the horizon of the left camera's tilt where the source knows it (the
  // simulator's rig, a logged run's run.json; a live camera's nominal mount is level).
  FollowCapability follower(person::WithCameraHorizon(o.bsfs, info.cameras[0]), initial_box);
  Recorder recorder(o.out, info, follower.DetailColumns(), MakeRecorderOptions(o));
  PipelineOptions po = o.pipeline;
  po.wall_clock_safety = !a.sim || !o.lockstep;
  Pipeline pipeline(a.source.get(), &follower, a.link.get(), &recorder, &DefaultClock(), po);
  RunStats stats = pipeline.Run();
  std::optional<RunResult::FollowTruth> truth;
  nlohmann::json extra;
  if (a.sim != nullptr) {
    RunResult::FollowTruth t;
    t.succeeded = !judge.failed();
    t.failure = judge.failure();
    t.time_followed_s = judge.time_followed_s();
    t.mean_distance_m = judge.mean_distance_m();
    t.max_distance_m = judge.max_distance_m();
    t.path_length_m = a.sim->session().path_length_m();
    t.frames = judge.frames();
    t.frames_in_view = judge.frames_in_view();
    extra["person_truth"] = {{"succeeded", t.succeeded},
                             {"failure", t.failure},
                             {"time_followed_s", t.time_followed_s},
                             {"frames", t.frames},
                             {"frames_in_view", t.frames_in_view},
                             {"mean_distance_m", t.mean_distance_m},
                             {"max_distance_m", t.max_distance_m},
                             {"path_length_m", t.path_length_m},
                             {"person", o.person_follow.person},
                             {"person_speed_mps", o.person_follow.speed_mps},
                             {"follow_distance_m", o.follow_criterion.follow_distance_m},
                             {"lost_timeout_s", o.follow_criterion.lost_timeout_s}};
    truth = t;
  }
  RunResult result = Finish(o, a, "follow", std::move(stats), extra);
  result.follow_truth = truth;
  return result;
}

RunResult RunDoors(const RunOptions& o) {
  std::string error;
  if (!o.Check(&error) || !o.door_tracker.Check(&error)) {
    throw InputError("run doors: " + error);
  }
  DoorsCapabilityOptions dco;
  dco.scene = o.door_scene;
  dco.detector = o.door_detector;
  dco.tracker = o.door_tracker;
  // Where each kind of camera's weights come from, for messages.
  std::filesystem::path calibrated_source("the built-in weights"), uncalibrated_source("the built-in weights");
  if (o.door_weights.empty()) {
    dco.weights_calibrated = doors::DefaultDoorWeights(true);
    dco.weights_uncalibrated = doors::DefaultDoorWeights(false);
  } else {
    // One file: for the calibration it was trained for; the other kind of camera gets the
    // shipped weights.
    const doors::DoorWeights w = doors::ReadDoorWeights(o.door_weights);
    dco.weights_calibrated = w.calibrated ? w : doors::DefaultDoorWeights(true);
    dco.weights_uncalibrated = w.calibrated ? doors::DefaultDoorWeights(false) : w;
    (w.calibrated ? calibrated_source : uncalibrated_source) = o.door_weights;
  }
  // Before any frame: a verifier missing from the weights fails at start, not at the first
  // detection.
  doors::RequireVerifier(o.door_detector, dco.weights_calibrated, calibrated_source);
  doors::RequireVerifier(o.door_detector, dco.weights_uncalibrated, uncalibrated_source);
  Assembly a = Assemble(o, Mode::kDoors, o.max_frames);
  const io::RunInfo info = a.source->Info();
  if (o.floor_calibrations.size() > info.cameras.size()) {
    throw InputError(fmt::format("--floor-calib: {} calibrations for {} camera(s)", o.floor_calibrations.size(),
                                 info.cameras.size()));
  }
  for (std::size_t i = 0; i < info.cameras.size(); ++i) {
    const io::CameraInfo& c = info.cameras[i];
    if (i < o.floor_calibrations.size()) {
      const doors::FloorCalibrationFile f = doors::ReadFloorCalibration(o.floor_calibrations[i]);
      if (f.image_width_px != c.width_px || f.image_height_px != c.height_px) {
        throw InputError(o.floor_calibrations[i],
                         fmt::format("calibrated at {}x{}, but camera {} ({}) gives {}x{} images", f.image_width_px,
                                     f.image_height_px, i + 1, c.name, c.width_px, c.height_px));
      }
      dco.calibrations.push_back(f.calibration);
    } else if (a.sim != nullptr) {
      dco.calibrations.push_back(doors::FloorCalibration{sim::ImageFromRobotFloor(c), c.mount.z_m});
    } else {
      dco.calibrations.push_back(std::nullopt);
    }
  }
  DoorsCapability detector(std::move(dco), info.cameras.size());
  Recorder recorder(o.out, info, detector.DetailColumns(), MakeRecorderOptions(o));
  PipelineOptions po = o.pipeline;
  po.wall_clock_safety = !a.sim || !o.lockstep;
  Pipeline pipeline(a.source.get(), &detector, a.link.get(), &recorder, &DefaultClock(), po);
  RunStats stats = pipeline.Run();
  // doors.csv: one row per door tracked.
  std::string csv = "camera,id,first_t_s,last_t_s,frames_tracked,detections,best_score,x_l,x_r,y_lt,y_lb,y_rt,y_rb,"
                    "floor_x_m,floor_y_m,odom_x_m,odom_y_m,odom_theta_rad,gt_x_m,gt_y_m,gt_yaw_rad\n";
  for (const SeenDoor& d : detector.doors()) {
    const std::string floor = d.floor_m ? fmt::format("{:.3f},{:.3f}", d.floor_m->x(), d.floor_m->y()) : ",";
    const std::string odom =
        d.odometry ? fmt::format("{:.3f},{:.3f},{:.4f}", d.odometry->x_m, d.odometry->y_m, d.odometry->theta_rad) : ",,";
    const std::string gt = d.gt ? fmt::format("{:.3f},{:.3f},{:.4f}", d.gt->x_m, d.gt->y_m, d.gt->yaw_rad) : ",,";
    csv += fmt::format("{},{},{:.3f},{:.3f},{},{},{:.3f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{:.1f},{},{},{}\n",
                       info.cameras.at(static_cast<std::size_t>(d.camera)).name, d.id, d.first_t_s, d.last_t_s,
                       d.last_seq - d.first_seq + 1, d.detections, d.best_score, d.last.x_l, d.last.x_r, d.last.y_lt,
                       d.last.y_lb, d.last.y_rt, d.last.y_rb, floor, odom, gt);
  }
  WriteFileAtomic(o.out / "doors.csv", csv);
  RunResult result = Finish(o, a, "doors", std::move(stats), {{"doors_seen", detector.doors().size()}});
  result.doors_seen = static_cast<int>(detector.doors().size());
  return result;
}

}  // namespace otsv::runner
