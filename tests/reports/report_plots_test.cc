// `otsv report`'s figures: scripts/plots.py run by RunPlots over small fixture result folders
// with known content, and the page that embeds them (or says they were skipped).

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "otsv/reports/html_report.h"
#include "otsv/reports/plots.h"
#include "test_util.h"

namespace otsv::reports {
namespace {

namespace fs = std::filesystem;

const char* const kPython = "/usr/bin/python3";

bool HaveMatplotlib() {
  return fs::exists(kPython) && std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

PlotOptions Options() {
  PlotOptions o;
  o.python = kPython;
  o.script = fs::path(OTSV_SOURCE_DIR) / "scripts" / "plots.py";
  return o;
}

bool IsPng(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in && std::string(magic + 1, 3) == "PNG" && fs::file_size(p) > 2000;
}

class ReportPlotsTest : public testing::TempDirTest {
 protected:
  // A pathfollow --sim folder: two variants, two runs each, on an L-shaped taught path.
  fs::path PathfollowFolder(const std::string& name, double lateral_offset) {
    Write(name + "/summary.json",
          R"({"metrics": {}, "timing": {}, "config": {"mode": "sim", "scenario": "lab", "command":
              "otsv eval pathfollow --sim lab --trials 2", "start_offset_lateral_m": )" +
              std::to_string(lateral_offset) + R"(, "start_offset_heading_deg": 0}})");
    Write(name + "/table_3_1.csv",
          "scenario,variant,trials,trials_completed,accuracy_m,repeatability_m,max_error_m,"
          "dissertation_accuracy_m,dissertation_repeatability_m,dissertation_max_error_m\n"
          "lab,combination,2,2,0.11,0.05,0.2,0.14,0.08,0.23\n"
          "lab,vision_only,2,1,0.5,0.3,0.7,0.3,0.18,0.45\n");
    std::string paths = "variant,run,x_m,y_m\n", err = "variant,run,distance_m,path_error_m\n";
    for (int k = 0; k <= 10; ++k) paths += "teach,teach," + std::to_string(k < 6 ? k : 5) + "," +
                                           std::to_string(k < 6 ? 0 : k - 5) + "\n";
    for (const char* v : {"combination", "vision_only"}) {
      for (const char* run : {"trial_00", "trial_01"}) {
        for (int k = 0; k <= 10; ++k) {
          paths += std::string(v) + "," + run + "," + std::to_string(k < 6 ? k : 5.1) + "," +
                   std::to_string(k < 6 ? 0.05 : k - 5) + "\n";
          err += std::string(v) + "," + run + "," + std::to_string(0.5 * k) + "," +
                 std::to_string(lateral_offset + 0.01 * k) + "\n";
        }
      }
    }
    Write(name + "/paths.csv", paths);
    Write(name + "/error_vs_distance.csv", err);
    Write(name + "/trials.csv", "variant,run,completed\ncombination,trial_00,1\n");
    return dir_ / name;
  }

  fs::path KltFolder() {
    Write("klt/summary.json", R"({"metrics": {}, "timing": {}, "config": {"source": "synthetic"}})");
    std::string csv = "condition,gain,bias,tracker,features,tracked,within_1px,survival,median_epe_px,mean_epe_px\n";
    for (const char* g : {"0.5", "1", "1.6"}) {
      for (const char* t : {"ours", "opencv"}) {
        csv += std::string("gain_") + g + "," + g + ",0," + t + ",10,9,9," + (t[0] == 'o' && t[1] == 'u' ? "0.9" : "0.2") +
               ",0.1,0.2\n";
      }
    }
    csv += "gain_1_0_bias_m40,1,-40,ours,10,8,8,0.8,0.1,0.2\nvignette,ramp,0,opencv,10,5,5,0.5,0.3,0.4\n";
    Write("klt/conditions.csv", csv);
    Write("klt/images.csv", "image,tracker,features,survival_gain_1_0,survival_gain_0_6\nsyn,ours,10,0.9,0.9\n");
    return dir_ / "klt";
  }

  fs::path GriefFolder() {
    Write("grief/summary.json", R"({"metrics": {}, "timing": {}, "config": {}})");
    Write("grief/grief_sets.csv",
          "set,method,pairs,turn_pairs,turn_correct,turn_none,turn_wrong_side,turn_direction_accuracy,"
          "still_pairs,still_none,dont_turn_share,shift_within_35px_share,median_abs_shift_error_px,ms_per_pair\n"
          "summer,shift_klt,8,6,5,1,0,0.8333,2,1,0.5,0.9,3,90\n"
          "summer,histogram,8,6,3,2,1,0.5,2,0,0,0.5,9,800\n"
          "all,shift_klt,8,6,5,1,0,0.8333,2,1,0.5,0.9,3,90\n"
          "all,histogram,8,6,3,2,1,0.5,2,0,0,0.5,9,800\n");
    return dir_ / "grief";
  }

  std::vector<ReportInput> Inputs(const std::vector<fs::path>& dirs) {
    std::vector<ReportInput> out;
    for (const auto& d : dirs) out.push_back(ReadReportInput(d));
    return out;
  }
};

TEST_F(ReportPlotsTest, DetectsEachEvalKindFromItsFiles) {
  const auto inputs = Inputs({PathfollowFolder("pf", 0), KltFolder(), GriefFolder()});
  EXPECT_EQ(DetectKind(inputs[0]), EvalKind::kPathfollowSim);
  EXPECT_EQ(DetectKind(inputs[1]), EvalKind::kKltBench);
  EXPECT_EQ(DetectKind(inputs[2]), EvalKind::kPathfollowGrief);
  Write("doors/summary.json", R"({"metrics": {}, "timing": {}, "config": {}})");
  Write("doors/roc_mcmc.csv", "threshold,fp_per_image,detection_rate\n0.5,0.1,0.8\n");
  Write("person/summary.json", R"({"metrics": {"precision_20px_bsfs": 0.9}, "timing": {}, "config": {}})");
  Write("other/summary.json", R"({"metrics": {}, "timing": {}, "config": {}})");
  // eval person --otb: its metrics nested per sequence, its trackers.csv.
  Write("otb/summary.json", R"({"metrics": {"Couple": {"precision_20px_struck": 0.7}}, "timing": {}, "config": {}})");
  Write("otb/trackers.csv", "sequence,tracker,frames,precision_20px\nCouple,struck,140,0.7\n");
  const auto more = Inputs({dir_ / "doors", dir_ / "person", dir_ / "other", dir_ / "otb"});
  EXPECT_EQ(DetectKind(more[0]), EvalKind::kDoors);
  EXPECT_EQ(DetectKind(more[1]), EvalKind::kPerson);
  EXPECT_EQ(DetectKind(more[2]), EvalKind::kOther);
  EXPECT_EQ(DetectKind(more[3]), EvalKind::kPerson);
}

TEST_F(ReportPlotsTest, DrawsTheExpectedFiguresAndThePageEmbedsThem) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  const auto inputs = Inputs({PathfollowFolder("pf", 0), KltFolder(), GriefFolder()});
  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  const PlotResult plots = RunPlots(inputs, out, Options());
  EXPECT_FALSE(plots.skipped);
  std::vector<std::string> files;
  for (const Figure& f : plots.figures) {
    files.push_back(f.file);
    EXPECT_TRUE(IsPng(out / f.file)) << f.file;
    EXPECT_FALSE(f.commands.empty()) << f.file;
  }
  const std::vector<std::string> expected = {"figures/pathfollow_table_3_1.png", "figures/pathfollow_paths_pf.png",
                                             "figures/pathfollow_error_pf.png", "figures/grief_turn_grief.png",
                                             "figures/klt_survival_klt.png"};
  EXPECT_EQ(files, expected);
  // No sensitivity figure from a single start offset.
  EXPECT_FALSE(fs::exists(out / "figures/pathfollow_sensitivity_lab.png"));
  EXPECT_EQ(plots.figures[0].commands[0], "otsv eval pathfollow --sim lab --trials 2");

  const std::string html = RenderHtmlReport(inputs, {}, plots);
  for (const auto& f : expected) EXPECT_NE(html.find("<img src=\"" + f + "\""), std::string::npos) << f;
  EXPECT_NE(html.find("id=\"kind-pathfollow_sim\""), std::string::npos);
  EXPECT_NE(html.find("id=\"kind-klt_bench\""), std::string::npos);
  EXPECT_NE(html.find("id=\"kind-pathfollow_grief\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"kind-doors\""), std::string::npos);  // no door folder given
  // Table 3.1: ours 0.11 beats the dissertation's 0.14 (bold), theirs 0.3 beats our 0.5.
  EXPECT_NE(html.find("<td class=\"num better\">0.11</td><td class=\"num\">0.14</td>"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"num\">0.5</td><td class=\"num better\">0.3</td>"), std::string::npos);
  // KLT headline: ours beside OpenCV at gain 0.5.
  EXPECT_NE(html.find("<td>gain_0.5</td><td class=\"num better\">0.9</td><td class=\"num\">0.2</td>"),
            std::string::npos);
}

// Person folders (issue 6): an open-loop eval on a four-frame stereo sequence whose
// centre errors are known, and a closed loop of two trials; and the corridor drive of the
// door eval (Fig. 5.25).
TEST_F(ReportPlotsTest, PersonAndCorridorFoldersGiveTheirTablesAndFigures) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  std::string seq_frames = "t_ns,image_left,image_right\n";
  std::string truth = "t_ns,box_left_x_px,box_left_y_px,box_left_w_px,box_left_h_px\n";
  for (int k = 0; k < 4; ++k) {
    const std::string name = "frames/left/00000" + std::to_string(k) + ".png";
    fs::create_directories(dir_ / "seq/frames/left");
    ASSERT_TRUE(cv::imwrite((dir_ / "seq" / name).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * k, 90, 160))));
    seq_frames += std::to_string(k) + "," + name + "," + name + "\n";
    truth += std::to_string(k) + ",20,10,20,30\n";
  }
  Write("seq/frames.csv", seq_frames);
  Write("seq/person.csv", truth);
  // BSFS within 20 px in 3 of 4 frames, KCF in 1 of 4.
  Write("person_seq/summary.json", R"({"metrics": {"precision_20px_bsfs": 0.75, "precision_20px_kcf": 0.25,
      "success_auc_bsfs": 0.6, "success_auc_kcf": 0.3, "first_frame": 0}, "timing": {},
      "config": {"mode": "seq", "command": "otsv eval person --seq seq", "seq": ")" + (dir_ / "seq").string() + "\"}}");
  std::string frames = "sequence,frame,tracker,x,y,w,h,centre_error_px,iou\n";
  const double bsfs[] = {0, 10, 30, 5}, kcf[] = {0, 25, 30, 40};
  for (int k = 0; k < 4; ++k) {
    frames += "seq," + std::to_string(k) + ",bsfs,20,10,20,30," + std::to_string(bsfs[k]) + ",0.8\n";
    frames += "seq," + std::to_string(k) + ",kcf,22,12,20,30," + std::to_string(kcf[k]) + ",0.4\n";
  }
  Write("person_seq/frames.csv", frames);
  Write("person_seq/trackers.csv",
        "sequence,tracker,frames,precision_20px,precision_50px,success_auc,frames_until_lost,mean_centre_error_px,"
        "fps,fps_source\nseq,bsfs,4,0.75,1,0.6,4,11.25,400,measured\nseq,kcf,4,0.25,1,0.3,4,23.75,300,measured\n");
  Write("person_sim/summary.json", R"({"metrics": {"trials": 2, "trials_succeeded": 1}, "timing": {},
      "config": {"mode": "sim", "command": "otsv eval person --sim person_follow --trials 2", "duration_s": 300,
      "follow_distance_m": 4}})");
  Write("person_sim/trials.csv",
        "trial,person,shirt,speed_mps,succeeded,time_followed_s,failure\n0,0,white,0.5,1,300,\n"
        "1,5,background,0.8,0,9.5,lost\n");
  Write("person_sim/trial_00.csv", "t_s,distance_m\n0,1.7\n150,2.5\n300,2.0\n");
  Write("person_sim/trial_01.csv", "t_s,distance_m\n0,1.7\n9.5,4.5\n");
  Write("corridor/summary.json", R"({"metrics": {"trials": 1, "doors_passed": 4, "doors_found": 2,
      "detection_rate_corridor": 0.5, "false_tracks": 3, "distance_m": 12, "fp_per_m": 0.25}, "timing": {},
      "config": {"command": "otsv eval doors --sim corridor_doors --trials 1"}})");
  Write("corridor/trials.csv", "trial,seed,frames,distance_m,doors_passed,doors_found,detection_rate,tracks,"
                               "false_tracks,fp_per_m\n0,1,300,12,4,2,0.5,5,3,0.25\n");
  Write("corridor/tracks.csv", "trial,camera,track,frames_tracked,true_door,frames_matched\n0,0,1,20,3,18\n");
  const auto inputs = Inputs({dir_ / "person_seq", dir_ / "person_sim", dir_ / "corridor"});
  EXPECT_EQ(DetectKind(inputs[0]), EvalKind::kPerson);
  EXPECT_EQ(DetectKind(inputs[1]), EvalKind::kPerson);
  EXPECT_EQ(DetectKind(inputs[2]), EvalKind::kDoors);

  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  const PlotResult plots = RunPlots(inputs, out, Options());
  EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
  std::vector<std::string> files;
  for (const Figure& f : plots.figures) {
    files.push_back(f.file);
    EXPECT_TRUE(IsPng(out / f.file)) << f.file;
  }
  const std::vector<std::string> expected = {
      "figures/doors_corridor_corridor.png", "figures/person_scores_person_seq.png",
      "figures/person_curves_person_seq_seq.png", "figures/person_examples_person_seq.png",
      "figures/person_trials_person_sim.png"};
  EXPECT_EQ(files, expected);

  const std::string html = RenderHtmlReport(inputs, {}, plots);
  // The tracker table, the best precision of the sequence in bold.
  EXPECT_NE(html.find("<td>bsfs</td><td class=\"num better\">0.75</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>kcf</td><td class=\"num\">0.25</td>"), std::string::npos);
  // The closed loop's outcome beside the dissertation's.
  EXPECT_NE(html.find("<b>1 of 2</b> trials followed to the end of 300 s (the dissertation: 9 of 10"),
            std::string::npos);
  EXPECT_NE(html.find("<td>background</td><td class=\"num\">0.8</td><td>no</td>"), std::string::npos);
  // The corridor beside Fig. 5.25's figures.
  EXPECT_NE(html.find("<td>corridor</td><td class=\"num\">1</td><td>2/4</td><td class=\"num\">0.5</td>"),
            std::string::npos);
}

TEST_F(ReportPlotsTest, SeveralStartOffsetsGiveTheSensitivityFigure) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  const auto inputs = Inputs({PathfollowFolder("offset_0", 0), PathfollowFolder("offset_1", 1),
                              PathfollowFolder("offset_2", 2)});
  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  const PlotResult plots = RunPlots(inputs, out, Options());
  EXPECT_TRUE(IsPng(out / "figures/pathfollow_sensitivity_lab.png"));
  ASSERT_FALSE(plots.figures.empty());
  EXPECT_EQ(plots.figures.back().file, "figures/pathfollow_sensitivity_lab.png");
  EXPECT_EQ(plots.figures.back().sources.size(), 3u);
  // Table 3.1 keeps the run without an offset only.
  const std::string html = RenderHtmlReport(inputs, {}, plots);
  EXPECT_NE(html.find("<td>offset_0</td>"), std::string::npos);
  EXPECT_EQ(html.find("<td>offset_1</td>"), std::string::npos);
  EXPECT_NE(html.find("2 folders with a fixed start offset"), std::string::npos);
}

TEST_F(ReportPlotsTest, WithoutMatplotlibThePageHasTheTablesAndOneWarning) {
  // A matplotlib package that fails to import, first on the path: what a machine without
  // python3-matplotlib looks like to the script.
  Write("fake/matplotlib/__init__.py", "raise ImportError('No module named matplotlib')\n");
  const char* old = std::getenv("PYTHONPATH");
  const std::string saved = old ? old : "";
  setenv("PYTHONPATH", (dir_ / "fake").c_str(), 1);
  const auto inputs = Inputs({PathfollowFolder("pf", 0), KltFolder()});
  const fs::path out = dir_ / "report";
  PlotResult plots;
  fs::create_directories(out);
  if (fs::exists(kPython)) plots = RunPlots(inputs, out, Options());
  if (old) setenv("PYTHONPATH", saved.c_str(), 1); else unsetenv("PYTHONPATH");
  if (!fs::exists(kPython)) GTEST_SKIP() << "no /usr/bin/python3; skipping";
  EXPECT_TRUE(plots.skipped);
  EXPECT_TRUE(plots.figures.empty());
  ASSERT_EQ(plots.warnings.size(), 1u);
  EXPECT_NE(plots.warnings[0].find("matplotlib is not installed"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "figures"));
  WriteHtmlReport(inputs, out, {}, plots);
  const std::string html = testing::ReadAll(out / "index.html");
  EXPECT_NE(html.find("<p class=\"warning\">plots skipped: matplotlib is not installed"), std::string::npos);
  EXPECT_NE(html.find("Table 3.1: accuracy and repeatability"), std::string::npos);
  EXPECT_EQ(html.find("<img"), std::string::npos);
}

TEST_F(ReportPlotsTest, MissingInterpreterSkipsAndABrokenInputFails) {
  const auto inputs = Inputs({KltFolder()});
  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  PlotOptions o = Options();
  o.python = (dir_ / "no-such-python").string();
  const PlotResult skipped = RunPlots(inputs, out, o);
  EXPECT_TRUE(skipped.skipped);
  ASSERT_EQ(skipped.warnings.size(), 1u);
  EXPECT_NE(skipped.warnings[0].find("cannot run"), std::string::npos);

  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  // conditions.csv without its survival column: the script fails, and so does RunPlots.
  Write("klt/conditions.csv", "condition,gain,bias,tracker\ngain_1,1,0,ours\n");
  const auto broken = Inputs({dir_ / "klt"});
  EXPECT_THROW(RunPlots(broken, out, Options()), std::runtime_error);
}

}  // namespace
}  // namespace otsv::reports
