// libFuzzer target: YOLO label files (datasets::ParseYoloLabels), as the door data sets use them.
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(yolo_labels)
