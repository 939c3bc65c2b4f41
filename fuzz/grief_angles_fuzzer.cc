// libFuzzer target: GRIEF monthly ground_truth/angles.txt (datasets::ParseGriefMonthly).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(grief_angles)
