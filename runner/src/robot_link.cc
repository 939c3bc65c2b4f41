#include "otsv/runner/robot_link.h"

namespace otsv::runner {

void NullRobotLink::Send(const Command& /*command*/) { ++sent_; }

std::map<std::string, std::int64_t> NullRobotLink::Counters() const { return {{"commands_sent", sent_.load()}}; }

}  // namespace otsv::runner
