// Private: the OSMesa (headless OpenGL) backend of DepthRenderer.
#pragma once

#include <memory>

#include "posecast/core/status.h"
#include "posecast/renderer/renderer.h"

namespace posecast {

/// Creates the OSMesa backend: the GPU-style rasteriser decides which triangle each pixel
/// centre sees (a "visibility buffer" of triangle ids in flat colours, float reversed-z depth),
/// then each pixel's range, depth, normal and labels are computed in double precision by
/// intersecting the pixel's ray with that triangle's plane, so values are exact to float
/// precision. Fails with a Status when no OSMesa context can be created.
StatusOr<std::unique_ptr<DepthRenderer>> CreateOsMesaRenderer();

}  // namespace posecast
