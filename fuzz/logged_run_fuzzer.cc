// libFuzzer target: a logged run: run.json, NUL, frames.csv (io::ParseRunJson, io::ParseLoggedRun).
// Build and run with scripts/fuzz; what the target accepts is in targets.cc.

#include "fuzz_main.h"

OTSV_FUZZ_TARGET(logged_run)
