#pragma once

// The figures of `otsv report`: the eval kind of each result folder, and scripts/plots.py
// (Python 3 with Debian's python3-matplotlib) run over them. The page degrades to tables
// when matplotlib (or Python) is missing: one warning, no figures.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace otsv::reports {

struct ReportInput;

// What made a result folder, from the files in it (the evals' fixed output names):
//   klt_bench         conditions.csv and images.csv          (otsv bench klt)
//   pathfollow_sim    table_3_1.csv                          (otsv eval pathfollow --sim/--runs)
//   pathfollow_grief  grief_sets.csv                         (otsv eval pathfollow --grief)
//   pathfollow_corridor transitions.csv and decisions.csv    (otsv eval pathfollow --corridor)
//   doors             table_5_1.csv, any roc_*.csv, or a corridor drive's tracks.csv
//                                                            (otsv eval doors, issue 5)
//   person            metrics precision_20px_* / success_auc_* (otsv eval person, issue 6)
//   other             anything else (shown as tables only)
enum class EvalKind { kKltBench, kPathfollowSim, kPathfollowGrief, kPathfollowCorridor, kDoors, kPerson, kOther };

std::string_view ToString(EvalKind kind);
// The section heading of a kind, e.g. "Path following in the simulator (Table 3.1)".
std::string_view KindTitle(EvalKind kind);
// Every kind, in the order the page shows them.
const std::vector<EvalKind>& AllKinds();

EvalKind DetectKind(const ReportInput& input);

struct Figure {
  EvalKind kind = EvalKind::kOther;
  std::string file;  // relative to the report folder, e.g. "figures/klt_survival_x.png"
  std::string title;
  std::string caption;
  std::vector<std::string> commands;  // what made the data, one per source folder
  std::vector<std::string> sources;   // the result folders drawn
  int width_px = 0;                   // the image's size, 0 when unknown
};

struct PlotOptions {
  bool enabled = true;
  std::string python = "python3";
  std::filesystem::path script;  // scripts/plots.py
};

struct PlotResult {
  std::vector<Figure> figures;
  // Set when the plots were skipped (no Python, no matplotlib) or some figure could not be
  // drawn; shown on the page and on stderr.
  std::vector<std::string> warnings;
  bool skipped = false;
};

// Runs `python script --out out_dir --input KIND DIR ...` (no shell) and reads back
// out_dir/figures.json. Exit 3 of the script (matplotlib missing) or Python missing:
// skipped, with one warning. Throws std::runtime_error when the script fails otherwise or its
// manifest is malformed.
PlotResult RunPlots(const std::vector<ReportInput>& inputs, const std::filesystem::path& out_dir,
                    const PlotOptions& options);

// Parses figures.json (the manifest the script writes). Throws InputError naming `path`.
PlotResult ReadFigureManifest(const std::filesystem::path& path);

}  // namespace otsv::reports
