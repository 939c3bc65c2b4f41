#include "targets.h"

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "otsv/base/error.h"
#include "otsv/datasets/otb_sequence.h"
#include "otsv/datasets/place_pairs.h"
#include "otsv/datasets/yolo_folder.h"
#include "otsv/doors/weights.h"
#include "otsv/eval/door_dataset.h"
#include "otsv/image/image_io.h"
#include "otsv/io/logged_run.h"
#include "otsv/io/teach_db.h"
#include "otsv/runner/udp.h"
#include "otsv/sim/scenario.h"
#include "otsv/sim/world.h"

namespace otsv::fuzz {
namespace {

namespace fs = std::filesystem;

// Runs `parse`; InputError is the one accepted failure.
template <typename F>
void ParsesOrInputError(F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
}

void TouchFile(const fs::path& path) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << "x";
}

// A folder of this process for the targets that need files on disk: the images that the
// GRIEF lists name, and the image file the image reader opens. Removed at exit.
class ScratchDir {
 public:
  ScratchDir() : dir_(fs::temp_directory_path() / ("otsv_fuzz_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
    TouchFile(dir_ / "summer.jpg");
    TouchFile(dir_ / "winter.jpg");
    // Monthly layout: places 01..02, months 01..03 (so some pairs of a mutated
    // angles.txt resolve and some do not).
    for (int month = 1; month <= 3; ++month) {
      for (int place = 1; place <= 2; ++place) {
        const char name[] = {'0', static_cast<char>('0' + month), '0', static_cast<char>('0' + place), '\0'};
        TouchFile(dir_ / "images" / (std::string(name) + ".jpg"));
      }
    }
    // A simulator door database with one image (the reader lists images, it does not
    // open them); DoorDb writes its three text files.
    TouchFile(dir_ / "door_db" / "images" / "0000.png");
    fs::create_directories(dir_ / "door_db" / "doors");
    fs::create_directories(dir_ / "door_db" / "floor");
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

const fs::path& Scratch() {
  static const ScratchDir dir;
  return dir.path();
}

void YoloLabels(std::string_view bytes) {
  ParsesOrInputError([&] { datasets::ParseYoloLabels(bytes, "labels/fuzz.txt"); });
}

void OtbRects(std::string_view bytes) {
  ParsesOrInputError([&] { datasets::ParseOtbRects(bytes, "groundtruth_rect.txt"); });
}

void OtbResult(std::string_view bytes) {
  ParsesOrInputError([&] { datasets::ParseOtbResultJson(bytes, "result.json"); });
}

void GriefPairs(std::string_view bytes) {
  for (const bool skip_bad : {false, true}) {
    datasets::PlacePairOptions options;
    options.skip_bad = skip_bad;
    ParsesOrInputError([&] { datasets::ParseGriefPairsCsv(bytes, Scratch() / "pairs.csv", options); });
  }
}

void GriefAngles(std::string_view bytes) {
  for (const bool skip_bad : {false, true}) {
    datasets::PlacePairOptions options;
    options.skip_bad = skip_bad;
    ParsesOrInputError([&] { datasets::ParseGriefMonthly(bytes, Scratch(), options); });
  }
}

// run.json, a NUL byte, then frames.csv.
void LoggedRun(std::string_view bytes) {
  const std::size_t nul = bytes.find('\0');
  const std::string run_json(bytes.substr(0, nul));
  const std::string frames_csv(nul == std::string_view::npos ? std::string_view() : bytes.substr(nul + 1));
  ParsesOrInputError([&] {
    const io::RunInfo info = io::ParseRunJson(run_json, "run/run.json");
    io::ReadLoggedRunOptions options;
    options.check_image_files = false;
    io::ParseLoggedRun("run", info, frames_csv, options);
  });
}

// CRC-32 as zlib computes it (bitwise: slow, but the inputs are small).
std::uint32_t Crc32(std::string_view bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// The last 4 bytes are replaced by the checksum of the rest, so that mutations reach the
// header and segment parsing instead of stopping at "checksum mismatch".
void TeachDb(std::string_view bytes) {
  std::string data(bytes);
  if (data.size() >= 4) {
    const std::uint32_t crc = Crc32(std::string_view(data).substr(0, data.size() - 4));
    for (std::size_t i = 0; i < 4; ++i) {
      data[data.size() - 4 + i] = static_cast<char>((crc >> (8 * i)) & 0xFFu);
    }
  }
  ParsesOrInputError([&] { io::ParseTeachDatabase(data, "teach.otsvteach"); });
}

void DoorWeights(std::string_view bytes) {
  ParsesOrInputError([&] { doors::ParseDoorWeights(std::string(bytes), "weights.json"); });
}

// A world file, or a scenario file (a world file with a "scenario" section).
void WorldFile(std::string_view bytes) {
  const std::string text(bytes);
  ParsesOrInputError([&] {
    if (text.find("\"scenario\"") != std::string::npos) {
      sim::ParseScenarioFile(text, "worlds/fuzz.json", 1);
    } else {
      sim::ParseWorld(text, "worlds/fuzz.json", 1);
    }
  });
}

// A simulator door database (eval::ReadDoorDataset): db.json, a NUL byte, the door labels
// of its one image (doors/0000.txt), a NUL byte, that image's floor homography
// (floor/0000.txt). A part left out is written empty.
void DoorDb(std::string_view bytes) {
  static constexpr std::array<const char*, 3> kFiles = {"db.json", "doors/0000.txt", "floor/0000.txt"};
  const fs::path root = Scratch() / "door_db";
  for (const char* file : kFiles) {
    const std::size_t nul = bytes.find('\0');
    const std::string_view part = bytes.substr(0, nul);
    bytes = nul == std::string_view::npos ? std::string_view() : bytes.substr(nul + 1);
    std::ofstream out(root / file, std::ios::binary | std::ios::trunc);
    out.write(part.data(), static_cast<std::streamsize>(part.size()));
  }
  for (const bool skip_bad : {false, true}) {
    for (const char* states : {"closed", "all"}) {
      eval::DoorDatasetOptions options;
      options.skip_bad = skip_bad;
      options.states = states;
      ParsesOrInputError([&] { eval::ReadDoorDataset(root, options); });
    }
  }
}

// The robot's odometry datagram, and the same bytes as a --robot / --listen address.
void UdpMessage(std::string_view bytes) {
  runner::OdometryMessage message;
  std::string why;
  runner::ParseOdometryMessage(bytes, &message, &why);
  ParsesOrInputError([&] { runner::ParseHostPort(std::string(bytes), "--robot"); });
}

// The first byte picks the file extension (OpenImageIO chooses its reader by it, then by
// content) and the colour mode; the rest is the file.
void Image(std::string_view bytes) {
  static constexpr std::array<const char*, 8> kExtensions = {".png", ".jpg", ".bmp", ".tif",
                                                             ".pnm", ".gif", ".tga", ".hdr"};
  if (bytes.empty()) return;
  const auto selector = static_cast<unsigned char>(bytes[0]);
  const fs::path path = Scratch() / (std::string("image") + kExtensions[selector % kExtensions.size()]);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data() + 1, static_cast<std::streamsize>(bytes.size() - 1));
  }
  const image::ColorMode mode = (selector / kExtensions.size()) % 2 == 0 ? image::ColorMode::kGray
                                                                         : image::ColorMode::kBgr;
  ParsesOrInputError([&] { image::ReadImage(path, mode); });
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"yolo_labels", YoloLabels}, {"otb_rects", OtbRects},       {"otb_result", OtbResult},
      {"grief_pairs", GriefPairs}, {"grief_angles", GriefAngles}, {"logged_run", LoggedRun},
      {"teach_db", TeachDb},       {"door_weights", DoorWeights}, {"world_file", WorldFile},
      {"udp_message", UdpMessage}, {"image", Image},             {"door_db", DoorDb},
  };
  return targets;
}

TargetFn FindTarget(std::string_view name) {
  for (const Target& t : Targets()) {
    if (t.name == name) return t.run;
  }
  return nullptr;
}

}  // namespace otsv::fuzz
