// libFuzzer target: the simulator's door database (eval::ReadDoorDataset): db.json, the
// door label lines and the floor homography, separated by NUL bytes.
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(door_db)
