#include "otsv/io/logged_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "otsv/base/error.h"
#include "test_util.h"

namespace otsv::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::InputErrorOf;
using testing::ReadAll;
using testing::WriteText;

constexpr int kFrames = 5;

// Seeded noise: any shifted, swapped or recompressed pixel would show.
cv::Mat NoiseImage(int rows, int cols, int type, unsigned seed) {
  cv::Mat image(rows, cols, type);
  std::mt19937 rng(seed);
  const std::size_t bytes = image.total() * image.elemSize();
  for (std::size_t i = 0; i < bytes; ++i) image.data[i] = static_cast<uchar>(rng() & 0xff);
  return image;
}

RunInfo TwoCameraInfo() {
  RunInfo info;
  info.source = "sim";
  info.scenario = "corridor_a";
  info.seed = 42;
  info.rate_hz = 15.0;
  CameraInfo left;
  left.name = "left";
  left.width_px = 32;
  left.height_px = 24;
  left.model = CameraModel::kPinhole;
  left.fx_px = 30.123456789;
  left.fy_px = 31.5;
  left.cx_px = 15.5;
  left.cy_px = 11.75;
  left.distortion = {-0.1, 0.01, 1e-4, -2e-4, 0.001};
  left.mount = {0.2, 0.06, 0.9, 0.0, 0.1, -0.05};
  CameraInfo right = left;
  right.name = "right";
  right.width_px = 20;
  right.height_px = 16;
  right.model = CameraModel::kWide;
  right.distortion = {0.1, 0.2, 0.3, 0.4};
  right.mount.y_m = -0.06;
  info.cameras = {left, right};
  info.robot_json = R"({"max_speed_mps":0.5,"max_turn_radps":1.25,"name":"pioneer"})";
  info.geodetic_origin = GeodeticOrigin{50.0755, 14.4378, 235.5};
  return info;
}

FrameRecord Frame(int i) {
  FrameRecord r;
  r.t_ns = 1'700'000'000'000'000'000 + std::int64_t{i} * 66'666'667;
  r.odom = {0.1 * i + 1.0 / 3.0, -0.02 * i, std::atan2(1.0, 7.0 + i)};
  if (i % 2 == 0) {
    r.gt = GroundTruthPose{0.1 * i + 1e-7, std::sqrt(2.0) * i,        0.05, 0.001 * i,
                           -0.002,         std::numbers::pi / (i + 3)};
  }
  if (i != 3) r.gnss = GnssFix{50.0755 + 1e-6 * i, 14.4378 - 1e-6 * i, 235.5 + 0.1 * i};
  return r;
}

// "frames/<camera>/NNNNNN.png", as the writer names frame i's image.
std::string FramePath(const std::string& camera, int i) {
  char number[16];
  std::snprintf(number, sizeof(number), "%06d", i);
  return "frames/" + camera + "/" + number + ".png";
}

std::vector<cv::Mat> Images(int i) {
  return {NoiseImage(24, 32, CV_8UC1, 100 + i), NoiseImage(16, 20, CV_8UC3, 200 + i)};
}

class LoggedRunTest : public testing::TempDirTest {
 protected:
  fs::path RunDir() const { return dir_ / "run"; }
  fs::path Csv() const { return RunDir() / "frames.csv"; }
  fs::path RunJson() const { return RunDir() / "run.json"; }

  // Writes the five-frame run; closed unless `close` is off (a run cut off by a crash).
  void WriteRun(bool close = true) {
    auto writer = LoggedRunWriter::Create(RunDir(), TwoCameraInfo());
    for (int i = 0; i < kFrames; ++i) writer.AppendFrame(Frame(i), Images(i));
    if (close) writer.Close();
  }

  // Replaces the field of `column` on line `line_no` (1-based, header = 1) of frames.csv.
  void SetField(int line_no, const std::string& column, const std::string& value) {
    std::vector<std::string> lines;
    std::istringstream in(ReadAll(Csv()));
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    const std::vector<std::string> columns = FramesCsvColumns(TwoCameraInfo());
    const auto col = std::find(columns.begin(), columns.end(), column) - columns.begin();
    ASSERT_LT(col, static_cast<std::ptrdiff_t>(columns.size()));
    std::vector<std::string> fields;
    std::istringstream line_in(lines.at(line_no - 1) + ",");
    for (std::string f; std::getline(line_in, f, ',');) fields.push_back(f);
    ASSERT_EQ(fields.size(), columns.size());
    fields[col] = value;
    std::string joined;
    for (std::size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
    lines[line_no - 1] = joined;
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    WriteText(Csv(), text);
  }

  void ReplaceInRunJson(const std::string& from, const std::string& to) {
    std::string text = ReadAll(RunJson());
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    WriteText(RunJson(), text);
  }
};

TEST_F(LoggedRunTest, RoundTripTwoCamerasFiveFrames) {
  WriteRun();
  const LoggedRun run = ReadLoggedRun(RunDir());
  EXPECT_FALSE(run.truncated_tail);
  EXPECT_TRUE(run.warnings.empty());

  const RunInfo want = TwoCameraInfo();
  EXPECT_EQ(run.info.source, want.source);
  EXPECT_EQ(run.info.scenario, want.scenario);
  EXPECT_EQ(run.info.seed, want.seed);
  EXPECT_EQ(run.info.rate_hz, want.rate_hz);
  EXPECT_EQ(run.info.robot_json, want.robot_json);  // already compact with sorted keys
  ASSERT_TRUE(run.info.geodetic_origin.has_value());
  EXPECT_EQ(run.info.geodetic_origin->lat_deg, want.geodetic_origin->lat_deg);
  EXPECT_EQ(run.info.geodetic_origin->lon_deg, want.geodetic_origin->lon_deg);
  EXPECT_EQ(run.info.geodetic_origin->alt_m, want.geodetic_origin->alt_m);
  ASSERT_TRUE(run.info.frame_count.has_value());
  EXPECT_EQ(*run.info.frame_count, kFrames);
  ASSERT_EQ(run.info.cameras.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const CameraInfo& got = run.info.cameras[c];
    const CameraInfo& exp = want.cameras[c];
    EXPECT_EQ(got.name, exp.name);
    EXPECT_EQ(got.width_px, exp.width_px);
    EXPECT_EQ(got.height_px, exp.height_px);
    EXPECT_EQ(got.model, exp.model);
    EXPECT_EQ(got.fx_px, exp.fx_px);
    EXPECT_EQ(got.fy_px, exp.fy_px);
    EXPECT_EQ(got.cx_px, exp.cx_px);
    EXPECT_EQ(got.cy_px, exp.cy_px);
    EXPECT_EQ(got.distortion, exp.distortion);
    EXPECT_EQ(got.mount.x_m, exp.mount.x_m);
    EXPECT_EQ(got.mount.y_m, exp.mount.y_m);
    EXPECT_EQ(got.mount.z_m, exp.mount.z_m);
    EXPECT_EQ(got.mount.roll_rad, exp.mount.roll_rad);
    EXPECT_EQ(got.mount.pitch_rad, exp.mount.pitch_rad);
    EXPECT_EQ(got.mount.yaw_rad, exp.mount.yaw_rad);
  }

  ASSERT_EQ(run.frames.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    SCOPED_TRACE(i);
    const FrameRecord& got = run.frames[i];
    const FrameRecord exp = Frame(i);
    EXPECT_EQ(got.t_ns, exp.t_ns);
    EXPECT_NEAR(got.odom.x_m, exp.odom.x_m, 1e-9);
    EXPECT_NEAR(got.odom.y_m, exp.odom.y_m, 1e-9);
    EXPECT_NEAR(got.odom.theta_rad, exp.odom.theta_rad, 1e-9);
    ASSERT_EQ(got.gt.has_value(), exp.gt.has_value());
    if (exp.gt) {
      EXPECT_NEAR(got.gt->x_m, exp.gt->x_m, 1e-9);
      EXPECT_NEAR(got.gt->y_m, exp.gt->y_m, 1e-9);
      EXPECT_NEAR(got.gt->z_m, exp.gt->z_m, 1e-9);
      EXPECT_NEAR(got.gt->roll_rad, exp.gt->roll_rad, 1e-9);
      EXPECT_NEAR(got.gt->pitch_rad, exp.gt->pitch_rad, 1e-9);
      EXPECT_NEAR(got.gt->yaw_rad, exp.gt->yaw_rad, 1e-9);
    }
    ASSERT_EQ(got.gnss.has_value(), exp.gnss.has_value());
    if (exp.gnss) {
      EXPECT_NEAR(got.gnss->lat_deg, exp.gnss->lat_deg, 1e-9);
      EXPECT_NEAR(got.gnss->lon_deg, exp.gnss->lon_deg, 1e-9);
      EXPECT_NEAR(got.gnss->alt_m, exp.gnss->alt_m, 1e-9);
    }
    ASSERT_EQ(got.image_paths.size(), 2u);
    EXPECT_EQ(got.image_paths[0], FramePath("left", i));
    EXPECT_EQ(got.image_paths[1], FramePath("right", i));
    const std::vector<cv::Mat> images = Images(i);
    const cv::Mat left = LoadFrameImage(run, i, 0, image::ColorMode::kGray);
    const cv::Mat right = LoadFrameImage(run, i, 1, image::ColorMode::kBgr);
    ASSERT_EQ(left.type(), CV_8UC1);
    ASSERT_EQ(right.type(), CV_8UC3);
    EXPECT_EQ(cv::norm(left, images[0], cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(right, images[1], cv::NORM_INF), 0.0);
  }
  EXPECT_THROW(LoadFrameImage(run, kFrames, 0), std::out_of_range);
  EXPECT_THROW(LoadFrameImage(run, 0, 2), std::out_of_range);
}

TEST_F(LoggedRunTest, FilesLookAsDocumented) {
  WriteRun();
  const std::string json = ReadAll(RunJson());
  EXPECT_THAT(json, HasSubstr(R"("format": "otsv-logged-run")"));
  EXPECT_THAT(json, HasSubstr(R"("version": 1)"));
  EXPECT_THAT(json, HasSubstr(R"("frame_count": 5)"));
  const std::string csv = ReadAll(Csv());
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t_ns,image_left,image_right,odom_x_m,odom_y_m,odom_theta_rad,gt_x_m,gt_y_m,"
            "gt_z_m,gt_roll_rad,gt_pitch_rad,gt_yaw_rad,gnss_lat_deg,gnss_lon_deg,gnss_alt_m");
  // Frame 3: no ground truth (odd) and no GNSS: nine empty cells at the end.
  EXPECT_THAT(csv, HasSubstr("frames/right/000003.png,"));
  EXPECT_THAT(csv, HasSubstr(",,,,,,,,,\n"));
  EXPECT_EQ(csv.back(), '\n');
}

TEST_F(LoggedRunTest, RunCutOffByACrashReadsUpToItsLastCompleteFrame) {
  WriteRun(/*close=*/false);
  std::string csv = ReadAll(Csv());
  ASSERT_EQ(csv.back(), '\n');
  const std::size_t last_start = csv.rfind('\n', csv.size() - 2) + 1;
  csv.resize(last_start + (csv.size() - last_start) / 2);  // middle of the last line
  WriteText(Csv(), csv);

  const LoggedRun run = ReadLoggedRun(RunDir());
  EXPECT_TRUE(run.truncated_tail);
  EXPECT_EQ(run.frames.size(), 4u);
  EXPECT_FALSE(run.info.frame_count.has_value());
  ASSERT_EQ(run.warnings.size(), 1u);
  EXPECT_THAT(run.warnings[0], HasSubstr("frames.csv:6"));
  EXPECT_EQ(run.frames.back().t_ns, Frame(3).t_ns);
}

TEST_F(LoggedRunTest, UnclosedRunWithoutCutReadsWhole) {
  WriteRun(/*close=*/false);
  const LoggedRun run = ReadLoggedRun(RunDir());
  EXPECT_FALSE(run.truncated_tail);
  EXPECT_EQ(run.frames.size(), static_cast<std::size_t>(kFrames));
}

TEST_F(LoggedRunTest, ClosedRunThatLostFramesIsAnError) {
  WriteRun();
  std::string csv = ReadAll(Csv());
  csv.resize(csv.rfind('\n', csv.size() - 2) + 1);  // drop the last whole line
  WriteText(Csv(), csv);
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("run.json"));
  EXPECT_THAT(error, HasSubstr("frame_count is 5"));
}

TEST_F(LoggedRunTest, NonNumericFieldNamesLineAndColumn) {
  WriteRun();
  SetField(3, "odom_y_m", "abc");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:3"));
  EXPECT_THAT(error, HasSubstr("odom_y_m"));
  EXPECT_THAT(error, HasSubstr("'abc'"));
}

TEST_F(LoggedRunTest, WrongFieldCountNamesLineAndColumn) {
  WriteRun();
  std::string csv = ReadAll(Csv());
  // Drop the last field of line 3 (the second frame): its final ",VALUE" before '\n'.
  std::size_t line3_end = csv.find('\n');
  line3_end = csv.find('\n', line3_end + 1);
  line3_end = csv.find('\n', line3_end + 1);
  const std::size_t last_comma = csv.rfind(',', line3_end);
  csv.erase(last_comma, line3_end - last_comma);
  WriteText(Csv(), csv);
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:3"));
  EXPECT_THAT(error, HasSubstr("gnss_alt_m"));
}

TEST_F(LoggedRunTest, NanOdometryIsAnError) {
  WriteRun();
  SetField(4, "odom_x_m", "nan");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:4"));
  EXPECT_THAT(error, HasSubstr("odom_x_m"));
}

TEST_F(LoggedRunTest, PartialGroundTruthIsAnError) {
  WriteRun();
  SetField(2, "gt_pitch_rad", "");  // line 2 = frame 0, which has ground truth
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:2"));
  EXPECT_THAT(error, HasSubstr("gt_pitch_rad"));
}

TEST_F(LoggedRunTest, NonIncreasingTimeIsAnError) {
  WriteRun();
  SetField(4, "t_ns", std::to_string(Frame(1).t_ns));  // frame 2 gets frame 1's time
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:4"));
  EXPECT_THAT(error, HasSubstr("t_ns"));
  EXPECT_THAT(error, HasSubstr("not greater"));
}

TEST_F(LoggedRunTest, MissingImageFileIsAnErrorNamingThePath) {
  WriteRun();
  fs::remove(RunDir() / "frames/right/000002.png");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:4"));
  EXPECT_THAT(error, HasSubstr("image_right"));
  EXPECT_THAT(error, HasSubstr("frames/right/000002.png"));
  ReadLoggedRunOptions options;
  options.check_image_files = false;
  EXPECT_EQ(ReadLoggedRun(RunDir(), options).frames.size(), static_cast<std::size_t>(kFrames));
}

TEST_F(LoggedRunTest, ImagePathLeavingTheRunIsAnError) {
  WriteRun();
  SetField(2, "image_left", "../elsewhere.png");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:2"));
  EXPECT_THAT(error, HasSubstr("image_left"));
}

TEST_F(LoggedRunTest, UnknownKeyInRunJsonIsNamed) {
  WriteRun();
  ReplaceInRunJson(R"("seed":)", R"("sed": 1, "seed":)");
  EXPECT_THAT(InputErrorOf([&] { ReadLoggedRun(RunDir()); }), HasSubstr("unknown key 'sed'"));
}

TEST_F(LoggedRunTest, UnknownNestedKeyIsNamedWithItsPath) {
  WriteRun();
  ReplaceInRunJson(R"("fy_px":)", R"("fy": 1, "fy_px":)");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("run.json"));
  EXPECT_THAT(error, HasSubstr("cameras[0].fy"));
}

TEST_F(LoggedRunTest, RobotIsFreeForm) {
  WriteRun();
  ReplaceInRunJson(R"("max_speed_mps":)", R"("anything_goes": [1, 2], "max_speed_mps":)");
  const LoggedRun run = ReadLoggedRun(RunDir());
  EXPECT_THAT(run.info.robot_json, HasSubstr("anything_goes"));
}

TEST_F(LoggedRunTest, NewerVersionAndOtherFormatAreRefused) {
  WriteRun();
  ReplaceInRunJson(R"("version": 1)", R"("version": 2)");
  EXPECT_THAT(InputErrorOf([&] { ReadLoggedRun(RunDir()); }), HasSubstr("newer"));
  ReplaceInRunJson(R"("otsv-logged-run")", R"("something-else")");
  EXPECT_THAT(InputErrorOf([&] { ReadLoggedRun(RunDir()); }), HasSubstr("format"));
}

TEST_F(LoggedRunTest, MalformedRunJsonNamesTheLine) {
  WriteRun();
  ReplaceInRunJson(R"("rate_hz": 15.0,)", R"("rate_hz": 15.0,,)");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("run.json:7"));
}

TEST_F(LoggedRunTest, WrongTypeInRunJsonNamesTheKey) {
  WriteRun();
  ReplaceInRunJson(R"("width_px": 32)", R"("width_px": "32")");
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("cameras[0].width_px"));
  EXPECT_THAT(error, HasSubstr("integer"));
}

TEST_F(LoggedRunTest, MissingRunJsonNamesTheFile) {
  fs::create_directories(RunDir());
  EXPECT_THAT(InputErrorOf([&] { ReadLoggedRun(RunDir()); }), HasSubstr("run.json"));
}

TEST_F(LoggedRunTest, HeaderThatDoesNotMatchTheCamerasIsAnError) {
  WriteRun();
  std::string csv = ReadAll(Csv());
  csv.replace(csv.find("image_right"), 11, "image_rite");
  WriteText(Csv(), csv);
  const std::string error = InputErrorOf([&] { ReadLoggedRun(RunDir()); });
  EXPECT_THAT(error, HasSubstr("frames.csv:1"));
  EXPECT_THAT(error, HasSubstr("image_rite"));
}

TEST_F(LoggedRunTest, CreateOnAFolderHoldingARunIsAnError) {
  WriteRun();
  const std::string error =
      InputErrorOf([&] { LoggedRunWriter::Create(RunDir(), TwoCameraInfo()); });
  EXPECT_THAT(error, HasSubstr("run.json"));
  EXPECT_THAT(error, HasSubstr("already holds a logged run"));
  // The refused Create left the run alone.
  EXPECT_EQ(ReadLoggedRun(RunDir()).frames.size(), static_cast<std::size_t>(kFrames));

  LoggedRunWriterOptions overwrite;
  overwrite.overwrite = true;
  auto writer = LoggedRunWriter::Create(RunDir(), TwoCameraInfo(), overwrite);
  writer.AppendFrame(Frame(0), Images(0));
  writer.Close();
  EXPECT_EQ(ReadLoggedRun(RunDir()).frames.size(), 1u);
  EXPECT_FALSE(fs::exists(RunDir() / "frames/left/000001.png"));
}

TEST_F(LoggedRunTest, WriterRefusesWhatTheReaderWouldReject) {
  auto writer = LoggedRunWriter::Create(RunDir(), TwoCameraInfo());
  writer.AppendFrame(Frame(0), Images(0));

  EXPECT_THAT(InputErrorOf([&] { writer.AppendFrame(Frame(0), Images(1)); }), HasSubstr("t_ns"));
  FrameRecord nan_odom = Frame(1);
  nan_odom.odom.x_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(InputErrorOf([&] { writer.AppendFrame(nan_odom, Images(1)); }),
              HasSubstr("odom_x_m"));
  std::vector<cv::Mat> wrong_size = Images(1);
  wrong_size[1] = NoiseImage(10, 10, CV_8UC3, 1);
  EXPECT_THAT(InputErrorOf([&] { writer.AppendFrame(Frame(1), wrong_size); }),
              HasSubstr("'right'"));
  EXPECT_THAT(InputErrorOf([&] { writer.AppendFrame(Frame(1), {Images(1)[0]}); }),
              HasSubstr("1 images given for 2 cameras"));

  // None of the refused frames reached the run.
  writer.AppendFrame(Frame(1), Images(1));
  writer.Close();
  EXPECT_EQ(ReadLoggedRun(RunDir()).frames.size(), 2u);
  EXPECT_THROW(writer.AppendFrame(Frame(2), Images(2)), std::logic_error);
}

TEST_F(LoggedRunTest, InvalidRunInfoIsRefused) {
  RunInfo info = TwoCameraInfo();
  info.cameras[1].name = "left";
  EXPECT_THAT(InputErrorOf([&] { LoggedRunWriter::Create(RunDir(), info); }),
              HasSubstr("used twice"));
  info = TwoCameraInfo();
  info.cameras[0].name = "left cam";
  EXPECT_THAT(InputErrorOf([&] { LoggedRunWriter::Create(RunDir(), info); }),
              HasSubstr("left cam"));
  info = TwoCameraInfo();
  info.cameras[1].distortion = {0.1, 0.2};
  EXPECT_THAT(InputErrorOf([&] { LoggedRunWriter::Create(RunDir(), info); }),
              HasSubstr("distortion"));
  info = TwoCameraInfo();
  info.robot_json = "[1]";
  EXPECT_THAT(InputErrorOf([&] { LoggedRunWriter::Create(RunDir(), info); }), HasSubstr("robot"));
  EXPECT_FALSE(fs::exists(RunJson()));
}

}  // namespace
}  // namespace otsv::io
