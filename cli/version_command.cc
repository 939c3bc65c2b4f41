// otsv version: this program's version and those of the libraries it was built with. Only
// this file includes the version headers.

#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <GeographicLib/Config.h>
#include <ceres/version.h>
#include <fmt/core.h>
#include <nlohmann/json.hpp>
#include <OpenImageIO/oiioversion.h>
#include <opencv2/core/version.hpp>

#include <iostream>
#include <string>

#include "commands.h"

#ifndef OTSV_VERSION
#error "OTSV_VERSION must be defined by the build (cli/CMakeLists.txt)"
#endif

namespace otsv::cli {
namespace {

std::string VersionText() {
  std::string text = VersionLine() + "\n";
  const auto line = [&text](const std::string& name, const std::string& version) {
    text += fmt::format("  {:<14}{}\n", name, version);
  };
  line("OpenCV", CV_VERSION);
  line("Eigen", fmt::format("{}.{}.{}", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
                            EIGEN_MINOR_VERSION));
  line("Ceres", CERES_VERSION_STRING);
  line("OpenImageIO", OIIO_VERSION_STRING);
  line("GeographicLib", GEOGRAPHICLIB_VERSION_STRING);
  line("CLI11", CLI11_VERSION);
  line("nlohmann-json", fmt::format("{}.{}.{}", NLOHMANN_JSON_VERSION_MAJOR,
                                    NLOHMANN_JSON_VERSION_MINOR, NLOHMANN_JSON_VERSION_PATCH));
  line("fmt", fmt::format("{}.{}.{}", FMT_VERSION / 10000, FMT_VERSION / 100 % 100,
                          FMT_VERSION % 100));
#if defined(__clang__)
  line("compiler", "clang " __clang_version__);
#elif defined(__GNUC__)
  line("compiler", "GCC " __VERSION__);
#endif
  return text;
}

}  // namespace

std::string VersionLine() { return std::string("otsv ") + OTSV_VERSION; }

void AddVersionCommand(CLI::App* app, CommandTable* table) {
  CLI::App* version =
      app->add_subcommand("version", "Print the versions of otsv and of its libraries");
  table->Add(version, [] {
    std::cout << VersionText() << std::flush;
    return 0;
  });
}

}  // namespace otsv::cli
