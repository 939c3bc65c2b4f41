#pragma once

// Door tracking of Sec. 5.8 of the dissertation: the doors detected frame by frame are
// associated with the doors tracked so far by the affinity of Eq. (5.29),
//     S(d1, d2) = S_pos(d1, d2) S_size(d1, d2) S_color(d1, d2),
// of position (Eq. 5.30), size (Eq. 5.31) and colour (the histogram intersection of
// Eq. 5.32). A door is tracked once T consecutive frames gave it a detection; a tracked door
// that no detection matches is carried by its two vertical edges, tracked from the previous
// frame (points along each edge tracked, and a least-squares line fitted through them),
// when the region between the tracked edges still has the door's colour (S_color above a
// threshold); after T consecutive frames without a detection its tracking ends.
//
//   DoorTracker tracker(options);
//   for each frame: scene = BuildDoorScene(image, ...); doors = DetectDoors(scene, ...);
//                   for (const TrackedDoor& t : tracker.Update(scene, doors)) ...
//
// Where the text is silent or loose (ours, each an option):
//   - Eq. (5.31) as printed compares x coordinates again; we compare the widths and the
//     heights of the two doors.
//   - The spreads sigma of Eq. (5.30)-(5.31) are fractions of the doors' mean width, so that
//     a near door (wide in the image) may move more pixels than a far one; eta_pos and
//     eta_size are 1, so S lies in [0, 1].
//   - The prediction of a door's position is its last one moved by its image velocity: the
//     motion of its box centre per frame, averaged over its updates (each new measurement
//     half the weight), at most a quarter of its width, and halved on each frame it was only
//     predicted.
//   - Association is greedy, the pair of highest S first, each door and detection used once.
//   - Joint feature tracking [13] (which lets points on a line borrow the motion their
//     neighbours can see) is replaced by a one-dimensional search: each point of an edge is
//     moved across the edge only, to the shift that minimises the SSD of a small window
//     (refined to subpixel by a parabola). Along a straight edge the motion along it cannot
//     be seen (the aperture problem: KLT's 2x2 matrix is singular there), and only the
//     edge's x is needed. Points on a flat stretch (no gradient across the edge) are left
//     out. The line fit is x = a (y - y_mid) + b, refitted once without points more than 2 px
//     off; the door's edge column is the fit at the edge's middle row.

#include <opencv2/core/mat.hpp>

#include <string>
#include <vector>

#include "otsv/doors/cues.h"
#include "otsv/doors/door_model.h"

namespace otsv::doors {

struct DoorTrackerOptions {
  double sigma_pos_frac = 0.5;   // Eq. (5.30): sigma_x = sigma_y = this x the mean width
  double sigma_size_frac = 0.3;  // Eq. (5.31): sigma of width and height differences
  double min_affinity = 0.2;     // S(d1, d2) of Eq. (5.29) to associate
  double min_line_color = 0.5;   // S_color of the region between tracked edges to keep it
  int confirm_frames = 3;        // T: consecutive detections before a door is tracked
  int max_missed_frames = 3;     // T: frames without a detection before tracking ends
  bool track_lines = true;       // carry an undetected door by its tracked edges
  // Ours: a detection that matches (S >= min_affinity) a door whose tracking ended at most
  // this many frames ago revives it, with its id and as tracked (the same door, seen again
  // after a few missed detections); 0: never, every new detection is a new door.
  int revive_frames = 10;
  int edge_points = 12;          // points tracked along each vertical edge
  int min_edge_points = 5;       // of which at least this many must be tracked per edge
  int edge_window_px = 5;        // half size of the window compared (11 x 7 px)
  int edge_search_px = 12;       // the shift searched, about the predicted one
  double edge_min_gradient = 8.0;  // grey levels across the window, to count a point

  bool Check(std::string* error) const;
};

enum class DoorUpdate { kDetection, kLines, kPredicted };
// "detection", "lines", "predicted".
std::string ToString(DoorUpdate update);

struct TrackedDoor {
  int id = 0;              // unique within a tracker, in order of first detection
  DoorHypothesis door;     // the door's current estimate (score: its last detection's)
  bool tracked = false;    // confirmed by confirm_frames consecutive detections
  int detections = 0;      // frames that gave it a detection
  int consecutive = 0;     // consecutive frames with a detection, up to this one
  int missed = 0;          // consecutive frames without one, up to this one
  int age = 0;             // frames since its first detection
  DoorUpdate last_update = DoorUpdate::kDetection;
  ColorHistogram color{};  // phi of Eq. (5.32), from its last detection
  double vx_px = 0, vy_px = 0;  // image velocity per frame (the prediction)
};

// Eq. (5.32): sum_i min(phi_1[i], phi_2[i]) / sum_i phi_1[i]; 0 when phi_1 is empty.
double ColorAffinity(const ColorHistogram& phi1, const ColorHistogram& phi2);
// Eq. (5.30) and (5.31) for two hypotheses (box centres, widths and heights).
double PositionAffinity(const DoorHypothesis& a, const DoorHypothesis& b, const DoorTrackerOptions& options);
double SizeAffinity(const DoorHypothesis& a, const DoorHypothesis& b, const DoorTrackerOptions& options);

class DoorTracker {
 public:
  // Throws InputError for options failing Check().
  explicit DoorTracker(const DoorTrackerOptions& options = {});

  // One frame: its scene (for the colour bins and the grey image) and the doors detected in
  // it. Returns every door alive after this frame, tentative ones included (see `tracked`).
  // Throws InputError when the frame's size differs from the previous one's.
  const std::vector<TrackedDoor>& Update(const DoorScene& scene, const std::vector<DoorHypothesis>& detections);

  const std::vector<TrackedDoor>& doors() const { return doors_; }
  int frames() const { return frames_; }
  const DoorTrackerOptions& options() const { return options_; }

 private:
  bool FollowEdges(const DoorScene& scene, TrackedDoor* door);

  DoorTrackerOptions options_;
  cv::Mat prev_gray_;
  struct Ended {
    TrackedDoor door;
    int frame;  // the frame its tracking ended
  };
  std::vector<Ended> ended_;  // tracked doors ended within revive_frames
  int width_ = 0, height_ = 0;
  std::vector<TrackedDoor> doors_;
  int next_id_ = 0;
  int frames_ = 0;
};

}  // namespace otsv::doors
