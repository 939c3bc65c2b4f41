#pragma once

// A contact sheet of the scenarios: for each, frames seen along its teleoperation path
// (start, a quarter, half, three quarters, end), one row per scenario, labelled, so that a
// reader sees what each one looks like.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace otsv::sim {

// Renders `frames_per_row` views of each named scenario at 320x240 (with the scenario's
// sensor model) and tiles them; CV_8UC3. Throws InputError for an unknown scenario.
cv::Mat MakeContactSheet(const std::vector<std::string>& scenarios, std::uint32_t seed,
                         int frames_per_row = 5);

}  // namespace otsv::sim
