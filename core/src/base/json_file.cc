#include "otsv/base/json_file.h"

#include <fstream>
#include <iterator>
#include <string>

#include "otsv/base/error.h"

namespace otsv {

nlohmann::json ParseJson(std::string_view text, const std::filesystem::path& path) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for "1e999"
    throw InputError(path, std::string("not valid JSON: ") + e.what());
  }
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open " + std::string(what));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "read error in " + std::string(what));
  return ParseJson(text, path);
}

}  // namespace otsv
