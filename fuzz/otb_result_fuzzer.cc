// libFuzzer target: OTB tracker result JSON (datasets::ParseOtbResultJson).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(otb_result)
