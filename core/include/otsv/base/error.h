#pragma once

// Errors that user input can cause (a bad file, a malformed line, a missing field).
// Programmer errors use assertions instead; bad input throws one of these with the
// file, line or field that was wrong, and the CLI turns it into one clear message on
// stderr and exit code 1.

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace otsv {

class InputError : public std::runtime_error {
 public:
  // "FILE:LINE: what" when line > 0, else "FILE: what"; "what" alone when file is empty.
  InputError(const std::filesystem::path& file, std::size_t line, const std::string& what);
  InputError(const std::filesystem::path& file, const std::string& what);
  explicit InputError(const std::string& what);

  const std::filesystem::path& file() const { return file_; }
  std::size_t line() const { return line_; }

 private:
  std::filesystem::path file_;
  std::size_t line_ = 0;
};

// Writing an output file failed (disk full, file too large, I/O error): an InputError
// naming the file, so the CLI reports it the same way, but a distinct type, so that the
// runner can tell a failing disk (a fault: the robot stops) from a record it refused.
class WriteError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace otsv
