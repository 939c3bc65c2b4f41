#pragma once

// Reading the project's JSON files (summaries, weights, calibrations, manifests, shard
// states) with one kind of error: an InputError naming the file.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string_view>

namespace otsv {

// Parses `text`; throws InputError(path, "not valid JSON: ...") when it is not JSON (also
// for numbers out of range such as 1e999).
nlohmann::json ParseJson(std::string_view text, const std::filesystem::path& path);

// Reads and parses the file; throws InputError(path, "cannot open <what>") when it cannot be
// read, and as ParseJson otherwise.
nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view what);

}  // namespace otsv
