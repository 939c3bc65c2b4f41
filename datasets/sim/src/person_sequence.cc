#include "otsv/sim/person_sequence.h"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "otsv/base/atomic_file.h"
#include "otsv/base/error.h"
#include "otsv/base/number.h"
#include "otsv/base/progress.h"
#include "otsv/io/logged_run.h"
#include "otsv/sim/session.h"

namespace otsv::sim {
namespace {

namespace fs = std::filesystem;

// Appends complete lines to a file with one write(2) each (as the logged-run writer does
// for frames.csv), so a killed process leaves only whole lines behind.
class LineAppender {
 public:
  explicit LineAppender(const fs::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw InputError(path, std::string("cannot open for appending: ") + std::strerror(errno));
  }
  ~LineAppender() {
    if (fd_ >= 0) ::close(fd_);
  }
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;

  void Append(const std::string& line) {
    std::size_t done = 0;
    while (done < line.size()) {
      const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw InputError(path_, std::string("append failed: ") + (n < 0 ? std::strerror(errno) : "no progress"));
      done += static_cast<std::size_t>(n);
    }
  }
  void Close() {
    if (fd_ < 0) return;
    const bool ok = ::fsync(fd_) == 0;
    ::close(fd_);
    fd_ = -1;
    if (!ok) throw InputError(path_, std::string("cannot sync: ") + std::strerror(errno));
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

std::string BoxCells(const cv::Rect2d& r) {
  return fmt::format("{:.3f},{:.3f},{:.3f},{:.3f}", r.x, r.y, r.width, r.height);
}

std::string PersonLine(std::int64_t t_ns, const PersonTruth& t) {
  return fmt::format("{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{},{},{:.4f},{:.4f},{:.5f},{:.4f}\n", t_ns,
                     BoxCells(t.left.box), BoxCells(t.right.box), t.left.distance_m, t.left.depth_m,
                     t.disparity_px, t.rig_disparity_px, t.left.visible_frac, t.right.visible_frac,
                     t.left.facing_camera ? 1 : 0, BoxCells(t.left.face_box), t.state.x_m, t.state.y_m,
                     t.state.heading_rad, t.state.speed_mps);
}

PoseRpy LerpBody(const PoseRpy& a, const PoseRpy& b, double s) {
  auto angle = [&](double x, double y) { return x + s * std::remainder(y - x, 2.0 * std::numbers::pi); };
  PoseRpy p;
  p.x_m = a.x_m + s * (b.x_m - a.x_m);
  p.y_m = a.y_m + s * (b.y_m - a.y_m);
  p.z_m = a.z_m + s * (b.z_m - a.z_m);
  p.roll_rad = angle(a.roll_rad, b.roll_rad);
  p.pitch_rad = angle(a.pitch_rad, b.pitch_rad);
  p.yaw_rad = angle(a.yaw_rad, b.yaw_rad);
  return p;
}

}  // namespace

Eigen::Vector2d PerfectFollowCommand(const Person& person, double t_s, double dt_s, const Pose2& robot,
                                     double distance_m, const RobotOptions& limits) {
  const PersonState now = person.StateAt(t_s), next = person.StateAt(t_s + dt_s);
  const Eigen::Vector2d p(now.x_m, now.y_m), r(robot.x_m, robot.y_m);
  const Eigen::Vector2d v_person = (Eigen::Vector2d(next.x_m, next.y_m) - p) / dt_s;
  const Eigen::Vector2d to = p - r;
  const double d = std::max(1e-6, to.norm());
  const Eigen::Vector2d u = to / d;
  const double bearing = std::remainder(std::atan2(to.y(), to.x()) - robot.theta_rad, 2.0 * std::numbers::pi);
  // Feed-forward of the person's motion (radial speed, bearing rate) plus proportional terms.
  const double radial = v_person.dot(u);
  const double bearing_rate = (u.x() * v_person.y() - u.y() * v_person.x()) / d;
  const double v = std::clamp(radial + 1.2 * (d - distance_m), 0.0, limits.max_speed_mps) *
                   std::max(0.0, std::cos(bearing));
  const double omega = std::clamp(bearing_rate + 3.0 * bearing, -limits.max_turn_radps, limits.max_turn_radps);
  return {v, omega};
}

bool PersonSequenceOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error != nullptr) *error = what;
    return false;
  };
  if (frames < 1 || frames > 1000000) return fail("--frames must be 1..1000000");
  if (!(speed_mps >= 0.2 && speed_mps <= 2.0)) return fail("--speed must be 0.2..2 m/s");
  if (other_walkers < 0 || other_walkers > 12) return fail("--walkers must be 0..12");
  if (width_px < 16 || height_px < 16 || width_px > 4096 || height_px > 4096) {
    return fail("--width and --height must be 16..4096");
  }
  if (!(stereo_lag_frames >= 0 && stereo_lag_frames <= 1)) return fail("--stereo-lag must be 0..1");
  if (!(follow_distance_m >= 0.8 && follow_distance_m <= 5)) return fail("--distance must be 0.8..5 m");
  std::string why;
  if (!robot.Check(&why)) return fail("robot: " + why);
  return true;
}

int PersonFollowIndex(Shirt shirt) {
  switch (shirt) {
    case Shirt::kWhite: return 0;
    case Shirt::kYellow: return 2;
    case Shirt::kBlue: return 3;
    case Shirt::kTextured: return 4;
    case Shirt::kBackground: return 5;
  }
  return 0;
}

std::vector<std::string> PersonCsvColumns() {
  std::vector<std::string> c = {"t_ns"};
  for (const char* box : {"box_left", "box_right"}) {
    for (const char* k : {"x", "y", "w", "h"}) c.push_back(fmt::format("{}_{}_px", box, k));
  }
  for (const char* k : {"distance_m", "depth_m", "disparity_px", "rig_disparity_px", "visible_frac",
                        "visible_frac_right", "facing_camera"}) {
    c.emplace_back(k);
  }
  for (const char* k : {"x", "y", "w", "h"}) c.push_back(fmt::format("face_left_{}_px", k));
  for (const char* k : {"person_x_m", "person_y_m", "person_heading_rad", "person_speed_mps"}) c.emplace_back(k);
  return c;
}

PersonSequenceResult WritePersonSequence(const PersonSequenceOptions& o, const fs::path& out_dir) {
  std::string error;
  if (!o.Check(&error)) throw InputError(error);
  PersonFollowOptions follow;
  follow.person = PersonFollowIndex(o.shirt);
  follow.speed_mps = o.speed_mps;
  follow.other_walkers = o.other_walkers;
  follow.duration_s = std::max(1.0, o.frames / 30.0);
  follow.start_behind_m = std::clamp(o.follow_distance_m + 0.25, 0.5, 5.0);
  PersonFollowScenario scene = MakePersonFollowScenario(follow, o.seed);
  const std::shared_ptr<const Person> person = scene.person;

  SessionOptions so;
  so.seed = o.seed;
  so.width_px = o.width_px;
  so.height_px = o.height_px;
  so.stereo = true;
  so.stereo_lag_frames = o.stereo_lag_frames;
  so.robot = o.robot;
  SimSession session(std::move(scene.scenario), so);

  io::LoggedRunWriterOptions writer_options;
  writer_options.overwrite = o.overwrite;
  io::RunInfo info = session.RunInfo();
  io::LoggedRunWriter writer = io::LoggedRunWriter::Create(out_dir, info, writer_options);
  const fs::path csv = out_dir / kPersonCsvName;
  std::string header;
  for (const std::string& c : PersonCsvColumns()) header += (header.empty() ? "" : ",") + c;
  WriteFileAtomic(csv, header + "\n");
  LineAppender appender(csv);

  Progress progress("sim person", static_cast<std::size_t>(o.frames), o.progress);
  PersonSequenceResult result;
  const double dt = session.dt_s();
  PoseRpy previous_body = session.frame().body;
  double distance_sum = 0, disparity_sum = 0;
  for (int k = 0; k < o.frames; ++k) {
    const SimFrame& frame = session.frame();
    // The right camera of an unsynchronised pair exposes stereo_lag_frames earlier, from
    // where the robot was then (as SimSession renders it).
    const double lag = o.stereo_lag_frames;
    const double right_lag_s = std::min(frame.t_s, lag * dt);
    const PoseRpy right_body = lag > 0 ? LerpBody(frame.body, previous_body, lag) : frame.body;
    const PersonTruth truth = PersonTruthAt(
        *person, frame.t_s, session.camera(0), session.WorldFromCamera(0), session.camera(1),
        sim::WorldFromCamera(right_body, session.cameras()[1].mount), so.stereo_baseline_m, right_lag_s);
    const io::FrameRecord record = writer.AppendFrame(session.Record(), frame.images);
    appender.Append(PersonLine(record.t_ns, truth));
    ++result.frames;
    result.frames_visible += truth.left.torso_in_image ? 1 : 0;
    result.frames_facing += truth.left.facing_camera ? 1 : 0;
    distance_sum += truth.left.distance_m;
    disparity_sum += truth.disparity_px;
    result.max_distance_m = std::max(result.max_distance_m, truth.left.distance_m);
    progress.Tick();
    if (k + 1 < o.frames) {
      const Eigen::Vector2d cmd =
          PerfectFollowCommand(*person, frame.t_s, dt, frame.truth, o.follow_distance_m, o.robot);
      previous_body = frame.body;
      session.Step(cmd.x(), cmd.y());
    }
  }
  appender.Close();
  writer.Close();
  result.duration_s = (result.frames - 1) * dt;
  result.mean_distance_m = distance_sum / result.frames;
  result.mean_disparity_px = disparity_sum / result.frames;
  result.path_length_m = session.path_length_m();
  result.render_fps = session.render_seconds() > 0 ? 2.0 * result.frames / session.render_seconds() : 0.0;
  return result;
}

std::vector<PersonCsvRow> ReadPersonCsv(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const std::vector<std::string> columns = PersonCsvColumns();
  std::vector<PersonCsvRow> rows;
  std::size_t pos = 0, line_no = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // a cut-off last line: dropped
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (line_no == 1) {
      if (cells != columns) throw InputError(path, 1, "header does not match the person.csv columns");
      continue;
    }
    if (cells.size() != columns.size()) {
      throw InputError(path, line_no, fmt::format("{} fields, {} expected", cells.size(), columns.size()));
    }
    std::vector<double> v(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::optional<double> parsed = ParseFiniteNumber(cells[i]);
      if (!parsed) {
        throw InputError(path, line_no, "column " + columns[i] + ": not a finite number: '" + cells[i] + "'");
      }
      v[i] = *parsed;
    }
    PersonCsvRow row;
    const std::optional<std::int64_t> parsed_t = ParseInteger<std::int64_t>(cells[0]);
    if (!parsed_t) throw InputError(path, line_no, "column t_ns: not an integer");
    const std::int64_t t_ns = *parsed_t;
    if (!rows.empty() && t_ns <= rows.back().t_ns) throw InputError(path, line_no, "column t_ns: not increasing");
    row.t_ns = t_ns;
    row.box_left = {v[1], v[2], v[3], v[4]};
    row.box_right = {v[5], v[6], v[7], v[8]};
    row.distance_m = v[9];
    row.depth_m = v[10];
    row.disparity_px = v[11];
    row.rig_disparity_px = v[12];
    row.visible_frac = v[13];
    row.visible_frac_right = v[14];
    if (v[15] != 0 && v[15] != 1) throw InputError(path, line_no, "column facing_camera: 0 or 1 expected");
    row.facing_camera = v[15] == 1;
    row.face_left = {v[16], v[17], v[18], v[19]};
    row.person_x_m = v[20];
    row.person_y_m = v[21];
    row.person_heading_rad = v[22];
    row.person_speed_mps = v[23];
    rows.push_back(row);
  }
  if (line_no == 0) throw InputError(path, "empty: no header line");
  return rows;
}

}  // namespace otsv::sim
