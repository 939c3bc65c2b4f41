// libFuzzer target: door weights JSON (doors::ParseDoorWeights).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(door_weights)
