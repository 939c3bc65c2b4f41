// libFuzzer target: GRIEF summer/winter pairs.csv (datasets::ParseGriefPairsCsv).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(grief_pairs)
