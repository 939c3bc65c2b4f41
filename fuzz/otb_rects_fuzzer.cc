// libFuzzer target: OTB groundtruth_rect.txt (datasets::ParseOtbRects).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(otb_rects)
