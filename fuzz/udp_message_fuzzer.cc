// libFuzzer target: UDP odometry datagrams and host:port options (runner::ParseOdometryMessage, ParseHostPort).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(udp_message)
