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

  // A door eval folder as `otsv eval doors --method all --ablation --convergence --calibration
  // both` writes it, with the files the report draws Fig. 5.14 and 5.18-5.23 from, and the page
  // of example detections.
  fs::path DoorFolder(bool uncalibrated) {
    Write("doors/summary.json", R"({"metrics": {"convergence_images": 2}, "timing": {"fps_ddmcmc_90_320x240": 8,
        "fps_wall_ddmcmc_90_320x240": 7.5, "fps_adaboost_320x240": 20, "ms_per_iteration_ddmcmc_weighted": 0.05},
        "config": {"command": "otsv eval doors --sim-n 20 --method all --ablation"}})");
    const std::string roc =
        "threshold,detection_rate_iou50,fp_per_image_iou50,detection_rate_iou30,fp_per_image_iou30\n"
        "0.9,0.1,0,0.1,0\n0.7,0.5,0.1,0.55,0.1\n0.5,0.8,0.4,0.85,0.3\n0.3,0.9,1.2,0.9,1\n";
    std::vector<std::string> methods = {"adaboost", "mcmc", "ddmcmc", "ddmcmc_90"};
    if (uncalibrated) methods.push_back("ddmcmc_uncalibrated");
    std::string table = "method,true_positive,false_positive,gt_doors,images,threshold\n";
    for (const std::string& m : methods) {
      Write("doors/roc_" + m + ".csv", roc);
      // mcmc: 18 of 20 doors at 0.1 false positives per image (the dissertation: 430/462 = 0.931,
      // 30/477 = 0.0629).
      table += m + (m == "mcmc" ? ",18,1,20,10,0.36\n" : ",12,5,20,10,0.36\n");
    }
    Write("doors/table_5_1.csv", table);
    Write("doors/ablation.csv", "name,cues,eer\nf1_width,width,0.2\ng4_color,color,0.26\nK1,width,0.2\n"
                                "K2,width+color,0.15\nK5,width+color+concavity,0.12\n");
    std::string cues = "curve,false_positive_rate,true_positive_rate\n";
    for (const char* c : {"f1_width", "g4_color", "K1", "K2", "K5"}) {
      cues += std::string(c) + ",0,0\n" + c + ",0.2,0.7\n" + c + ",0.5,0.9\n" + c + ",1,1\n";
    }
    Write("doors/ablation_roc.csv", cues);
    Write("doors/candidates_roc.csv",
          "threshold,false_positive_rate,true_positive_rate\ninf,0,0\n0.5,0.1,0.8\n0,1,1\n");
    Write("doors/convergence.csv", "iteration,mcmc_weighted,ddmcmc_weighted\n1,0.2,0.3\n2,0.25,0.4\n3,0.3,0.45\n");
    fs::create_directories(dir_ / "doors/examples");
    cv::Mat img(60, 80, CV_8UC3, cv::Scalar(200, 200, 200));
    img(cv::Rect(10, 10, 20, 45)).setTo(cv::Scalar(0, 255, 0));
    EXPECT_TRUE(cv::imwrite((dir_ / "doors/examples/ddmcmc_000.png").string(), img));
    EXPECT_TRUE(cv::imwrite((dir_ / "doors/examples/adaboost_000.png").string(), img));
    Write("doors/examples.csv", "file,method,image,tp,fp,missed\nexamples/ddmcmc_000.png,ddmcmc,img/000.png,1,0,0\n"
                                "examples/adaboost_000.png,adaboost,img/000.png,0,1,1\n");
    return dir_ / "doors";
  }

  // Runs the script over `inputs` into dir_/report and checks that every figure is a PNG;
  // returns the figures' files in order.
  std::vector<std::string> PlotFiles(const std::vector<ReportInput>& inputs, PlotResult* plots) {
    const fs::path out = dir_ / "report";
    fs::create_directories(out);
    *plots = RunPlots(inputs, out, Options());
    std::vector<std::string> files;
    for (const Figure& f : plots->figures) {
      files.push_back(f.file);
      EXPECT_TRUE(IsPng(out / f.file)) << f.file;
    }
    return files;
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

  PlotResult plots;
  const std::vector<std::string> files = PlotFiles(inputs, &plots);
  EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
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

TEST_F(ReportPlotsTest, DoorFolderGivesFig518To523Table51AndTheEers) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  const auto inputs = Inputs({DoorFolder(true)});
  ASSERT_EQ(DetectKind(inputs[0]), EvalKind::kDoors);
  PlotResult plots;
  const std::vector<std::string> files = PlotFiles(inputs, &plots);
  EXPECT_TRUE(plots.warnings.empty()) << plots.warnings.front();
  for (const Figure& f : plots.figures) {
    ASSERT_EQ(f.commands.size(), 1u) << f.file;
    EXPECT_EQ(f.commands[0], "otsv eval doors --sim-n 20 --method all --ablation") << f.file;
  }
  const std::vector<std::string> expected = {
      "figures/doors_roc_methods_doors.png",      "figures/doors_roc_calibration_doors.png",
      "figures/doors_roc_single_cues_doors.png",  "figures/doors_roc_combinations_doors.png",
      "figures/doors_eer_doors.png",              "figures/doors_convergence_doors.png",
      "figures/doors_examples_doors.png"};
  EXPECT_EQ(files, expected);

  const std::string html = RenderHtmlReport(inputs, {}, plots);
  const std::size_t section = html.find("id=\"kind-doors\""), folders = html.find("<h2>Result folders</h2>");
  ASSERT_NE(section, std::string::npos);
  const std::string doors = html.substr(section, folders - section);
  EXPECT_NE(doors.find("<img src=\"figures/doors_roc_calibration_doors.png\""), std::string::npos);
  EXPECT_NE(doors.find("Fig. 5.19"), std::string::npos);
  EXPECT_NE(doors.find("green outlines are true positives, red false positives, grey detections of doors that count neither way, blue boxes the labelled doors"),
            std::string::npos);
  // Table 5.1 beside the dissertation's: MCMC's 18 of 20 and 1 false positive on 10 images
  // against its 430 and 30; our rates 0.9 and 0.1 beside its 0.931 (better, bold) and 0.0629.
  EXPECT_NE(doors.find("<td>doors</td><td>mcmc</td><td class=\"num\">10</td><td class=\"num\">20</td>"
                       "<td class=\"num\">18</td><td class=\"num\">430</td><td class=\"num\">1</td>"
                       "<td class=\"num\">30</td><td class=\"num\">0.9</td><td class=\"num better\">0.931</td>"
                       "<td class=\"num\">0.1</td><td class=\"num better\">0.0629</td>"),
            std::string::npos);
  // ddmcmc_90 has no row in the dissertation's table.
  EXPECT_NE(doors.find("<td>ddmcmc_90</td><td class=\"num\">10</td><td class=\"num\">20</td><td class=\"num\">12"
                       "</td><td>-</td>"),
            std::string::npos);
  // The EER table: K5 the lowest (bold), beside the dissertation's 0.05; a single cue without one.
  EXPECT_NE(doors.find("<td>K5</td><td>width + color + concavity</td><td class=\"num better\">0.12</td>"
                       "<td class=\"num\">0.05</td>"),
            std::string::npos);
  EXPECT_NE(doors.find("<td>g4_color</td><td>color</td><td class=\"num\">0.26</td><td>-</td>"), std::string::npos);
  // The speed section: DDMCMC at 90% beside the dissertation's 4.2 frames/s.
  const std::size_t speed = html.find("<section id=\"speed\">");
  ASSERT_NE(speed, std::string::npos);
  EXPECT_NE(html.find("<td>door detection, ddmcmc_90, 320x240</td><td class=\"num\">8</td><td class=\"num\">7.5</td>"
                      "<td>frames/s</td><td class=\"num\">4.2</td>",
                      speed),
            std::string::npos);
  EXPECT_NE(html.find("<td>door search, one iteration, ddmcmc_weighted</td><td class=\"num\">20000</td><td>-</td>"
                      "<td>iterations/s</td><td>-</td>",
                      speed),
            std::string::npos);
}

TEST_F(ReportPlotsTest, CalibrationFigureOnlyWithBothCurves) {
  if (!HaveMatplotlib()) GTEST_SKIP() << "python3-matplotlib not installed for /usr/bin/python3; skipping";
  const auto inputs = Inputs({DoorFolder(false)});
  const fs::path out = dir_ / "report";
  fs::create_directories(out);
  const PlotResult plots = RunPlots(inputs, out, Options());
  ASSERT_FALSE(plots.figures.empty());
  EXPECT_EQ(plots.figures[0].file, "figures/doors_roc_methods_doors.png");
  for (const Figure& f : plots.figures) EXPECT_NE(f.file, "figures/doors_roc_calibration_doors.png");
  EXPECT_FALSE(fs::exists(out / "figures/doors_roc_calibration_doors.png"));
}

// eval pathfollow --corridor: its own kind, a table per variant and gate, and the figure.
TEST_F(ReportPlotsTest, CorridorTransitionsGetTheirOwnSection) {
  Write("pf_corridor/summary.json", R"({"metrics": {
      "combination_gate0.8": {"transitions_expected": 2, "transitions_found": 2, "within_truth": 1,
        "share_within_truth": 0.5, "mean_abs_offset_frames": 2.5, "median_abs_offset_frames": 2.5,
        "max_abs_offset_frames": 4},
      "vision_only_gate0.8": {"transitions_expected": 2, "transitions_found": 1, "within_truth": 0,
        "share_within_truth": 0, "mean_abs_offset_frames": 6, "median_abs_offset_frames": 6,
        "max_abs_offset_frames": 6}},
      "timing": {"us_per_replay_step": 50},
      "config": {"command": "otsv eval pathfollow --corridor data", "segments": 3, "segment_s": 1,
                 "assumed_rate_hz": 10}})");
  Write("pf_corridor/transitions.csv",
        "variant,min_progress,segment,milestone_ref_frame,truth_query_frames,transition_query_frame,offset_frames,"
        "within_truth,taught_features\ncombination,0.8,1,10,8 9 10 11 12,9,-1,1,5\n"
        "combination,0.8,2,20,18 19 20 21 22,16,-4,0,6\nvision_only,0.8,1,10,8 9 10 11 12,16,6,0,5\n"
        "vision_only,0.8,2,20,18 19 20 21 22,-1,,0,6\n");
  Write("pf_corridor/decisions.csv", "variant,min_progress,query_frame,segment,state,reason,features,delta,"
                                     "heading_right_rad\ncombination,0.8,0,0,following,,5,0.01,0.02\n");
  const auto inputs = Inputs({dir_ / "pf_corridor"});
  ASSERT_EQ(DetectKind(inputs[0]), EvalKind::kPathfollowCorridor);
  PlotResult plots;
  if (HaveMatplotlib()) {
    const fs::path out = dir_ / "report";
    fs::create_directories(out);
    plots = RunPlots(inputs, out, Options());
    ASSERT_EQ(plots.figures.size(), 1u);
    EXPECT_EQ(plots.figures[0].file, "figures/pathfollow_corridor_pf_corridor.png");
    EXPECT_EQ(plots.figures[0].kind, EvalKind::kPathfollowCorridor);
    EXPECT_TRUE(IsPng(out / plots.figures[0].file));
  }
  const std::string html = RenderHtmlReport(inputs, {}, plots);
  EXPECT_NE(html.find("id=\"kind-pathfollow_corridor\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"kind-other\""), std::string::npos);
  EXPECT_NE(html.find("<td>pf_corridor</td><td>combination</td><td class=\"num\">0.8</td><td>2/2</td>"
                      "<td class=\"num\">1</td><td class=\"num\">0.5</td><td class=\"num\">2.5</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>vision_only</td><td class=\"num\">0.8</td><td>1/2</td>"), std::string::npos);
  // The replay step in the speed table: 50 us, 20000 steps/s, beside Sec. 3.4's 30 Hz.
  EXPECT_NE(html.find("<td>path following, one replay step</td><td class=\"num\">20000</td><td>-</td>"
                      "<td>steps/s</td><td class=\"num\">30</td>"),
            std::string::npos);
}

// The speed table over several kinds: KLT microseconds per frame inverted, ours and OpenCV's;
// person baselines measured in the run; no section when no folder has a timing it knows.
TEST_F(ReportPlotsTest, SpeedTableOverEveryInput) {
  Write("klt/summary.json", R"({"metrics": {}, "timing": {"us_per_frame_ours": 250, "us_per_frame_opencv": 200,
      "mean_us_per_frame_ours": 260, "timing_features": 60, "timing_size": "320x240"}, "config": {}})");
  Write("klt/conditions.csv", "condition,gain,bias,tracker,survival\ngain_1,1,0,ours,0.9\n");
  Write("klt/images.csv", "image,tracker\nsyn,ours\n");
  Write("person/summary.json", R"({"metrics": {"precision_20px_bsfs": 0.9}, "timing": {"fps_bsfs_320x240": 400,
      "fps_bsfs": 400, "fps_kcf": 50}, "config": {"machine": "test box"}})");
  // eval person --otb: trackers timed per sequence in trackers.csv only (bsfs_mono also in the timing).
  Write("otb/summary.json", R"({"metrics": {}, "timing": {"fps_bsfs_mono": 100}, "config": {}})");
  Write("otb/trackers.csv", "sequence,tracker,frames,precision_20px,fps,fps_source\n"
                            "a,struck,100,0.7,10,reported\nb,struck,100,0.8,40,reported\n"
                            "a,kcf,100,0.5,100,measured\na,bsfs_mono,100,0.6,100,measured\n");
  const auto inputs = Inputs({dir_ / "klt", dir_ / "person", dir_ / "otb"});
  const std::string html = RenderHtmlReport(inputs);
  // struck: 200 frames in 10 + 2.5 s = 16 frames/s; kcf measured; bsfs_mono from its timing key only.
  EXPECT_NE(html.find("<td>person tracking, struck (baseline; reported by its authors, not measured here), over 2 "
                      "sequences</td><td class=\"num\">16</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>person tracking, kcf (baseline), over 1 sequence</td><td class=\"num\">100</td>"),
            std::string::npos);
  EXPECT_EQ(html.find("bsfs_mono (measured)"), std::string::npos);
  EXPECT_NE(html.find("<a href=\"#speed\">Speed</a>"), std::string::npos);
  EXPECT_NE(html.find("<td>KLT tracking, ours, 60 features, 320x240 (median frame)</td><td class=\"num\">4000</td>"
                      "<td>-</td><td>frames/s</td><td class=\"num\">30</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>KLT tracking, opencv (baseline), 60 features, 320x240 (median frame)</td>"
                      "<td class=\"num\">5000</td><td>-</td><td>frames/s</td><td>-</td>"),
            std::string::npos);
  const std::size_t speed = html.find("<section id=\"speed\">"), folders = html.find("<h2>Result folders</h2>");
  ASSERT_NE(speed, std::string::npos);
  EXPECT_EQ(html.substr(speed, folders - speed).find("mean_us_per_frame_ours"), std::string::npos);
  EXPECT_NE(html.find("<td>person tracking, bsfs, 320x240</td><td class=\"num\">400</td><td>-</td><td>frames/s</td>"
                      "<td class=\"num\">16</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>person tracking, kcf (baseline)</td><td class=\"num\">50</td><td>-</td><td>frames/s</td>"
                      "<td>-</td>"),
            std::string::npos);
  // The machine column: the person summary names one, the KLT summary none.
  EXPECT_NE(html.find("<td>fps_kcf</td><td>test box</td>"), std::string::npos);
  // fps_bsfs is fps_bsfs_320x240 without the size: one row.
  EXPECT_EQ(html.substr(speed, folders - speed).find("<td>fps_bsfs</td>"), std::string::npos);
  EXPECT_NE(html.substr(speed, folders - speed).find("<td>fps_bsfs_320x240</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>us_per_frame_ours</td><td>not recorded</td>"), std::string::npos);

  Write("plain/summary.json", R"({"metrics": {}, "timing": {"wall_s": 3}, "config": {}})");
  const std::string none = RenderHtmlReport(Inputs({dir_ / "plain"}));
  EXPECT_EQ(none.find("id=\"speed\""), std::string::npos);
  // No summary names its machine: no machine column.
  const std::string klt = RenderHtmlReport(Inputs({dir_ / "klt"}));
  EXPECT_NE(klt.find("<td>us_per_frame_ours</td></tr>"), std::string::npos);
  EXPECT_NE(klt.find("(summary.json does not name it)"), std::string::npos);
  // Every folder on one machine: named once above the table, no column.
  const std::string one = RenderHtmlReport(Inputs({dir_ / "person"}));
  EXPECT_NE(one.find("ours from the machine that ran each eval: test box.</p>"), std::string::npos);
  EXPECT_NE(one.find("<td>fps_kcf</td></tr>"), std::string::npos);
}

}  // namespace
}  // namespace otsv::reports
