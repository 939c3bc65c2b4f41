#pragma once

// Every output file is written to a temporary name beside it and renamed when complete, so
// an interrupted run never leaves a half-written file that looks whole, and a failed write
// (disk full, file too large, permission) leaves the previous file intact. Every step is
// checked: each write(2), fsync(2), close(2) and the rename; a failure throws WriteError
// naming the final path and saying which step failed and why (strerror).

#include <filesystem>
#include <fstream>  // kept for the files that include it through this header
#include <memory>
#include <ostream>
#include <string>
#include <string_view>

namespace otsv {

// Writes `contents` to `path` atomically. Throws WriteError (an InputError) naming the path
// on failure.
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
  // Flushes, syncs and renames onto the final path. Throws WriteError on failure; the
  // temporary file is removed and `path` is untouched.
  void Commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  class Buffer;  // a write(2)-checking stream buffer on the temporary file's descriptor
  std::filesystem::path path_;
  std::filesystem::path tmp_path_;
  std::unique_ptr<Buffer> buffer_;
  std::ostream out_;
  bool committed_ = false;
};

}  // namespace otsv
