// libFuzzer target: image files through the image reader (image::ReadImage): extension byte, then the file.
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(image)
