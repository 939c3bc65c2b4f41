#pragma once

// The fuzz targets as plain functions, shared by the libFuzzer binaries (fuzz/*_fuzzer.cc,
// clang only) and by the regression test (tests/fuzz/fuzz_regressions_test.cc, every build),
// which feeds them the inputs under tests/fuzz_regressions/<target>/.
//
// Each target hands its bytes to one parser and accepts exactly two outcomes: the input
// parses, or the parser throws otsv::InputError. Anything else escapes: another exception
// type (std::terminate in the fuzzer, a failed test in gtest), a crash, or a sanitizer
// report.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace otsv::fuzz {

using TargetFn = void (*)(std::string_view bytes);

struct Target {
  std::string_view name;  // also the folder name under tests/fuzz_regressions/
  TargetFn run;
};

// Every target, by name: yolo_labels, otb_rects, otb_result, grief_pairs, grief_angles,
// logged_run, teach_db, door_weights, world_file, udp_message, image, door_db.
const std::vector<Target>& Targets();

// The target called `name`, or nullptr.
TargetFn FindTarget(std::string_view name);

}  // namespace otsv::fuzz
