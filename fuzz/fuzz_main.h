#pragma once

// OTSV_FUZZ_TARGET(name): the libFuzzer entry point of the target `name` of targets.h.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "targets.h"

#define OTSV_FUZZ_TARGET(name)                                                     \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    static const otsv::fuzz::TargetFn run = otsv::fuzz::FindTarget(#name);        \
    run(std::string_view(reinterpret_cast<const char*>(data), size));             \
    return 0;                                                                      \
  }
