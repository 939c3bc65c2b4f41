// libFuzzer target: the teach database (io::ParseTeachDatabase), checksum fixed up by the target.
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(teach_db)
