// libFuzzer target: simulator world and scenario files (sim::ParseWorld, sim::ParseScenarioFile).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(world_file)
