#pragma once

// The weights shipped with otsv, trained by Adaboost on a simulator door database (the
// command that made each is in its "training" field and in the README): the files
// core/src/doors/default_weights_{calibrated,uncalibrated}.json, compiled in.

#include "otsv/doors/weights.h"

namespace otsv::doors {

DoorWeights DefaultDoorWeights(bool calibrated);

}  // namespace otsv::doors
