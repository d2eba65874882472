// Private: the Embree ray-casting backend of DepthRenderer.
#pragma once

#include <memory>

#include "posecast/core/status.h"
#include "posecast/renderer/renderer.h"

namespace posecast {

/// Creates an Embree renderer with its own RTCDevice; fails when the device cannot start.
StatusOr<std::unique_ptr<DepthRenderer>> CreateEmbreeRenderer();

}  // namespace posecast
