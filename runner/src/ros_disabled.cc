// A build without the ROS node (-DOTSV_WITH_ROS=OFF, the default): the ROS source and
// robot link are refused with an error that says how to build them.

#include "otsv/base/error.h"
#include "otsv/runner/ros.h"

namespace otsv::runner {
namespace {

[[noreturn]] void Unavailable() {
  throw InputError(
      "this otsv was built without the ROS node: install Debian's libroscpp-dev, libsensor-msgs-dev, "
      "libnav-msgs-dev and libgeometry-msgs-dev and configure with -DOTSV_WITH_ROS=ON");
}

}  // namespace

bool RosAvailable() { return false; }

void StartRosNode(const std::string&) { Unavailable(); }

std::unique_ptr<Source> MakeRosImageSource(const RosOptions&, const Clock*) { Unavailable(); }

std::unique_ptr<RobotLink> MakeRosRobotLink(const RosOptions&, const Clock*) { Unavailable(); }

}  // namespace otsv::runner
