// The bad input table (tests/bad_inputs/cases, README "Bad input table"). Each case is a
// folder:
//   cmd              the otsv arguments, one line of shell words; {out} is the output folder
//   expected_stderr  what otsv must print on stderr, exactly ({out} stands for the folder)
//   expected_exit    its exit code
//   out/             (optional) what the output folder holds before the run; without it,
//                    previous.txt and summary.json as an earlier run would have left them
//   anything else    the case's input files
// The case folder is copied to a temporary folder and otsv runs there, so inputs are named
// by relative paths. After the run every file that was in the output folder is unchanged
// and no temporary file is left in it. Every case is listed in the README's table.

#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "test_util.h"

namespace otsv {
namespace {

namespace fs = std::filesystem;
using testing::ReadAll;

std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = text.find(from, pos)) != std::string::npos; pos += to.size()) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Every regular file under `dir`, by relative path, with its content.
std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadAll(e.path());
  }
  return files;
}

std::vector<std::string> CaseNames() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(OTSV_BAD_INPUTS_DIR)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Runs `command` with /bin/sh; its wait status.
int RunShell(const std::string& command) {
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

struct Case {
  std::string name;
  fs::path source, in, out, err;
  std::string command;
  std::map<std::string, std::string> before;
  int status = -1;
};

class BadInputsTest : public testing::TempDirTest {};

TEST_F(BadInputsTest, EachCaseGivesItsMessageAndExitCodeAndLosesNothing) {
  const std::vector<std::string> names = CaseNames();
  ASSERT_GE(names.size(), 20u);
  const std::string readme = ReadAll(OTSV_README);
  std::vector<Case> cases;
  for (const std::string& name : names) {
    Case c;
    c.name = name;
    c.source = fs::path(OTSV_BAD_INPUTS_DIR) / name;
    ASSERT_TRUE(fs::exists(c.source / "cmd") && fs::exists(c.source / "expected_stderr") &&
                fs::exists(c.source / "expected_exit"))
        << name << ": a case needs cmd, expected_stderr and expected_exit";
    EXPECT_NE(readme.find("| `" + name + "` |"), std::string::npos) << name << ": not in the README's table";
    c.in = dir_ / name / "in";
    c.out = dir_ / name / "out";
    c.err = dir_ / name / "stderr.txt";
    fs::create_directories(c.in);
    fs::copy(c.source, c.in, fs::copy_options::recursive);
    fs::remove_all(c.in / "out");
    fs::create_directories(c.out);
    if (fs::is_directory(c.source / "out")) {
      fs::copy(c.source / "out", c.out, fs::copy_options::recursive);
    } else {
      testing::WriteText(c.out / "previous.txt", "written by an earlier run\n");
      testing::WriteText(c.out / "summary.json", "{\"metrics\": {\"earlier\": 1}, \"timing\": {}, \"config\": {}}\n");
    }
    c.before = Snapshot(c.out);
    const std::string args = Replace(Trim(ReadAll(c.source / "cmd")), "{out}", Quote(c.out.string()));
    c.command = "cd " + Quote(c.in.string()) + " && exec " + Quote(OTSV_BINARY) + " " + args + " >/dev/null 2>" +
                Quote(c.err.string()) + " </dev/null";
    cases.push_back(std::move(c));
  }

  // Four at a time: most of each run is the binary's start.
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 4; ++w) {
    workers.emplace_back([&] {
      for (std::size_t i; (i = next++) < cases.size();) cases[i].status = RunShell(cases[i].command);
    });
  }
  for (std::thread& t : workers) t.join();

  for (const Case& c : cases) {
    SCOPED_TRACE("case " + c.name + ": " + c.command);
    ASSERT_TRUE(WIFEXITED(c.status)) << "otsv did not exit normally (a crash?), wait status " << c.status;
    EXPECT_EQ(WEXITSTATUS(c.status), std::stoi(ReadAll(c.source / "expected_exit")));
    const std::string expected = Replace(ReadAll(c.source / "expected_stderr"), "{out}", c.out.string());
    EXPECT_EQ(ReadAll(c.err), expected);

    // Nothing that was in the output folder is gone or changed; no temporary file is left.
    const std::map<std::string, std::string> after = Snapshot(c.out);
    for (const auto& [path, text] : c.before) {
      const auto it = after.find(path);
      ASSERT_NE(it, after.end()) << path << " was removed";
      EXPECT_EQ(it->second, text) << path << " was changed";
    }
    for (const auto& [path, text] : after) {
      EXPECT_EQ(fs::path(path).filename().string().find(".tmp."), std::string::npos) << path << " left behind";
    }
  }
}

}  // namespace
}  // namespace otsv
