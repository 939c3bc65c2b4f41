#include "otsv/sim/teach_run.h"

#include "otsv/base/progress.h"
#include "otsv/io/logged_run.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/session.h"

namespace otsv::sim {

bool TeachRunOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) {
    return fail("--width and --height must be 16..4096");
  }
  SimCameraSpec spec;
  spec.model = camera;
  std::string why;
  if (!spec.Check(&why)) return fail("--camera: " + why);
  if (!(stereo_lag_frames >= 0 && stereo_lag_frames <= 1)) return fail("--stereo-lag must be 0..1");
  if (max_frames < 0) return fail("--frames must be >= 0");
  return true;
}

TeachRunResult RenderTeachRun(const TeachRunOptions& o, const std::filesystem::path& out_dir) {
  SessionOptions session_options;
  session_options.seed = o.seed;
  session_options.camera = o.camera;
  session_options.width_px = o.width_px;
  session_options.height_px = o.height_px;
  session_options.stereo = o.stereo;
  session_options.textures_dir = o.textures_dir;
  session_options.stereo_lag_frames = o.stereo_lag_frames;
  SimSession session(MakeScenario(o.scenario, o.seed), session_options);
  const Scenario& scenario = session.scenario();

  io::LoggedRunWriterOptions writer_options;
  writer_options.overwrite = o.overwrite;
  writer_options.image_extension = o.image_extension;
  io::LoggedRunWriter writer = io::LoggedRunWriter::Create(out_dir, session.RunInfo(), writer_options);
  TeleopDriver driver(scenario.teleop);

  // The script's length bounds the run: at most 10 minutes of simulated time.
  const int limit = o.max_frames > 0 ? o.max_frames : static_cast<int>(600.0 * scenario.rate_hz);
  Progress progress("sim render " + scenario.name, static_cast<std::size_t>(limit), o.progress);
  TeachRunResult result;
  for (int k = 0; k < limit; ++k) {
    const SimFrame& frame = session.frame();
    writer.AppendFrame(session.Record(), frame.images);
    ++result.frames;
    progress.Tick();
    const Eigen::Vector2d cmd = driver.Command(frame.truth, session_options.robot);
    if (driver.done()) break;  // the operator has reached the end of the path
    if (k + 1 < limit) session.Step(cmd.x(), cmd.y());
  }
  writer.Close();
  result.duration_s = (result.frames - 1) * session.dt_s();
  result.path_length_m = session.path_length_m();
  result.render_fps = session.render_seconds() > 0
                          ? result.frames * static_cast<double>(session.cameras().size()) / session.render_seconds()
                          : 0;
  return result;
}

}  // namespace otsv::sim
