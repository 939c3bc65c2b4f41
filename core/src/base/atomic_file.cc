#include "otsv/base/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "otsv/base/error.h"

namespace otsv {
namespace {

std::filesystem::path TempPathFor(const std::filesystem::path& path) {
  // Same directory, so the final rename stays on one file system and is atomic. The counter
  // keeps two writers of one path in one process (threads) off each other's temporary file.
  // (Appended piece by piece: GCC 12 gives a false -Wrestrict on "." + std::string&&.)
  static std::atomic<unsigned> counter{0};
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp.";
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(counter++);
  return path.parent_path() / name;
}

// fsync so that a power cut after the rename cannot leave an empty file under the new name.
void SyncFile(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents) {
  AtomicFileWriter writer(path);
  writer.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  writer.Commit();
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path)
    : path_(std::move(path)), tmp_path_(TempPathFor(path_)) {
  out_.open(tmp_path_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw InputError(path_, std::string("cannot open for writing: ") + std::strerror(errno));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
  }
}

void AtomicFileWriter::Commit() {
  if (committed_) return;
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok || out_.fail()) {
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
    throw InputError(path_, "write failed (disk full?); previous file left unchanged");
  }
  SyncFile(tmp_path_);
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) {
    const std::string reason = ec.message();  // before remove() overwrites ec
    std::filesystem::remove(tmp_path_, ec);
    throw InputError(path_, "cannot rename temporary file into place: " + reason);
  }
  committed_ = true;
}

}  // namespace otsv
