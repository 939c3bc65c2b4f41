#include "otsv/base/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <streambuf>
#include <system_error>
#include <vector>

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

std::string Reason(int err) { return std::strerror(err); }

}  // namespace

// A stream buffer over a file descriptor that checks every write(2) and keeps the first
// error's errno, so that Commit() can say why a write failed (ENOSPC, EFBIG, EIO).
class AtomicFileWriter::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd), buffer_(64 * 1024) { setp(buffer_.data(), buffer_.data() + buffer_.size()); }
  ~Buffer() override { CloseFd(); }

  int fd() const { return fd_; }
  int error() const { return error_; }
  // Closes the descriptor; the errno of a failed close(2), else 0.
  int CloseFd() {
    if (fd_ < 0) return 0;
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!Drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return Drain() ? 0 : -1; }

 private:
  bool Drain() {
    if (error_ != 0) return false;
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = n < 0 ? errno : EIO;
        return false;
      }
      p += n;
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

void WriteFileAtomic(const std::filesystem::path& path, std::string_view contents) {
  AtomicFileWriter writer(path);
  writer.stream().write(contents.data(), static_cast<std::streamsize>(contents.size()));
  writer.Commit();
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path)
    : path_(std::move(path)), tmp_path_(TempPathFor(path_)), out_(nullptr) {
  const int fd = ::open(tmp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(path_, "cannot open for writing: " + Reason(errno));
  buffer_ = std::make_unique<Buffer>(fd);
  out_.rdbuf(buffer_.get());
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!committed_) {
    buffer_->CloseFd();
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
  }
}

void AtomicFileWriter::Commit() {
  if (committed_) return;
  auto fail = [&](const std::string& what) {
    buffer_->CloseFd();
    std::error_code ec;
    std::filesystem::remove(tmp_path_, ec);
    return WriteError(path_, what + "; previous file left unchanged");
  };
  out_.flush();
  if (!out_) {
    throw fail(buffer_->error() != 0 ? "write failed: " + Reason(buffer_->error())
                                     : std::string("write failed (stream error)"));
  }
  // fsync before the rename, so that a power cut after it cannot leave an empty file under
  // the final name; a failed fsync is a failed write (the data may not be on the disk).
  if (::fsync(buffer_->fd()) != 0) throw fail("sync failed: " + Reason(errno));
  if (const int err = buffer_->CloseFd(); err != 0) throw fail("close failed: " + Reason(err));
  std::error_code ec;
  std::filesystem::rename(tmp_path_, path_, ec);
  if (ec) throw fail("cannot rename temporary file into place: " + ec.message());
  committed_ = true;
}

}  // namespace otsv
