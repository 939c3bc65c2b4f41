#pragma once

// Door data for the door evals and training: the simulator's door database (`otsv sim
// doors-db`, layout in datasets/README.md: db.json, images/, doors/, floor/) with labels
// in the model of Sec. 5.1 and the floor homography, or any YOLO folder (the public sets
// under ../shared/data/doors) with boxes only.

#include <Eigen/Core>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "otsv/doors/door_model.h"

namespace otsv::eval {

struct DoorLabel {
  // Box in the pixel-corner convention of the YOLO reader, in the image as stored.
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  // The door model of Sec. 5.1 (the simulator's database only).
  std::optional<doors::DoorHypothesis> model;
  bool lintel_visible = false;
  std::string state = "closed";  // closed, ajar, open; YOLO: "closed" unless the class says
};

struct DoorImage {
  std::filesystem::path image_path;
  int index = 0;  // position in the data set (sorted by name): the split key
  std::vector<DoorLabel> doors;    // counted doors
  std::vector<DoorLabel> ignored;  // doors that count neither way (other states, classes)
  std::optional<Eigen::Matrix3d> image_from_floor;
};

struct DoorDataset {
  std::filesystem::path root;
  bool simulator = false;
  double camera_height_m = 0.30;
  std::vector<DoorImage> images;
  std::vector<std::string> warnings;
  std::size_t skipped = 0;
};

struct DoorDatasetOptions {
  std::vector<int> door_classes = {0};  // YOLO class ids counted as doors
  // Simulator: door states counted ("closed"; "all" counts ajar and open too); the
  // others are ignored (a detection on them is neither a hit nor a false positive).
  std::string states = "closed";
  bool skip_bad = false;  // skip a bad item with a warning and a count instead of failing
};

// Reads a simulator database when root/db.json says "otsv-door-db", else a YOLO folder.
// Throws InputError naming the file and line for bad labels (unless skip_bad), a label
// without an image, coordinates outside the image, an empty data set.
DoorDataset ReadDoorDataset(const std::filesystem::path& root, const DoorDatasetOptions& options = {});

// The deterministic split: image i is a training image when i % 5 == 0 (a fifth, as the
// dissertation trained on 100 of 577), else a test image. "train", "test" or "all".
bool InSplit(int index, const std::string& split);

}  // namespace otsv::eval
