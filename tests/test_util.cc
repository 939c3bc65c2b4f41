#include "test_util.h"

#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "otsv/datasets/data_root.h"

namespace otsv::testing {

std::optional<std::filesystem::path> FindDataRoot() {
  const std::filesystem::path root = datasets::ResolveDataRoot("");
  if (std::filesystem::is_directory(root)) return root;
  return std::nullopt;
}

std::filesystem::path MakeTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("otsv_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

LimitedRun RunLimited(const ChildLimits& limits, const std::function<std::string()>& f) {
  int fds[2];
  if (::pipe(fds) != 0) return {LimitedRun::Outcome::kCrashed, std::string("pipe: ") + std::strerror(errno)};
  const pid_t pid = ::fork();
  if (pid < 0) return {LimitedRun::Outcome::kCrashed, std::string("fork: ") + std::strerror(errno)};
  if (pid == 0) {
    ::close(fds[0]);
    ::signal(SIGXFSZ, SIG_IGN);
    char code = 'C';
    std::string message;
    const rlimit limit{static_cast<rlim_t>(limits.max_file_bytes), static_cast<rlim_t>(limits.max_file_bytes)};
    const std::string size = "size=" + std::to_string(limits.small_disk_bytes);
    if (limits.max_file_bytes > 0 && ::setrlimit(RLIMIT_FSIZE, &limit) != 0) {
      message = std::string("setrlimit: ") + std::strerror(errno);
    } else if (!limits.small_disk.empty() &&
               (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
                ::mount("tmpfs", limits.small_disk.c_str(), "tmpfs", 0, size.c_str()) != 0)) {
      code = 'S';
      message = std::string("cannot mount a small tmpfs (needs root): ") + std::strerror(errno);
    } else {
      try {
        message = f();
        code = 'R';
      } catch (const InputError& e) {
        code = 'I';
        message = e.what();
      } catch (const std::exception& e) {
        code = 'E';
        message = e.what();
      }
    }
    const std::string out = code + message;
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n = ::write(fds[1], out.data() + done, out.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || text.empty()) {
    return {LimitedRun::Outcome::kCrashed,
            WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) : "exited without a report"};
  }
  const char code = text[0];
  text.erase(0, 1);
  switch (code) {
    case 'R': return {LimitedRun::Outcome::kReturned, text};
    case 'I': return {LimitedRun::Outcome::kInputError, text};
    case 'E': return {LimitedRun::Outcome::kOtherException, text};
    case 'S': return {LimitedRun::Outcome::kSkipped, text};
    default: return {LimitedRun::Outcome::kCrashed, text};
  }
}

void TempDirTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = MakeTempDir(std::string(info->test_suite_name()) + "_" + info->name());
}

void TempDirTest::TearDown() { std::filesystem::remove_all(dir_); }

std::filesystem::path TempDirTest::Write(const std::filesystem::path& relative,
                                         const std::string& text) {
  const std::filesystem::path path = dir_ / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace otsv::testing
