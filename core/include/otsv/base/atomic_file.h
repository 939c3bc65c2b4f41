#pragma once

// Every output file is written to a temporary name beside it and renamed when complete, so
// an interrupted run never leaves a half-written file that looks whole, and a failed write
// (disk full, permission) leaves the previous file intact.

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace otsv {

// Writes `contents` to `path` atomically. Throws InputError naming the path on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents);

// Streaming variant: write through stream(), then Commit(). If the object is destroyed
// without Commit() (an exception, an early return), the temporary file is removed and
// `path` is untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& stream() { return out_; }
  // Flushes, syncs and renames onto the final path. Throws InputError on failure.
  void Commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace otsv
