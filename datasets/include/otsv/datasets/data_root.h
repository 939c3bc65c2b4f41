#pragma once

#include <filesystem>
#include <string>

namespace otsv::datasets {

// The data root: `flag_value` (from --data-root) when not empty, else the OTSV_DATA
// environment variable when set and not empty, else ../shared/data next to the repository
// (fixed at configure time). The path is returned whether or not it exists; readers report
// a missing folder themselves, naming it.
std::filesystem::path ResolveDataRoot(const std::string& flag_value);

}  // namespace otsv::datasets
