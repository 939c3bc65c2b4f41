#include "otsv/base/error.h"

namespace otsv {
namespace {

std::string Format(const std::filesystem::path& file, std::size_t line, const std::string& what) {
  if (file.empty()) return what;
  std::string out = file.string();
  // Appended piece by piece: GCC 12 gives a false -Wrestrict on ":" + std::string&&.
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
  }
  out += ": ";
  out += what;
  return out;
}

}  // namespace

InputError::InputError(const std::filesystem::path& file, std::size_t line,
                       const std::string& what)
    : std::runtime_error(Format(file, line, what)), file_(file), line_(line) {}

InputError::InputError(const std::filesystem::path& file, const std::string& what)
    : InputError(file, 0, what) {}

InputError::InputError(const std::string& what) : std::runtime_error(what) {}

}  // namespace otsv
