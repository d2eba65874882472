#include "posecast/renderer/depth_frame.h"

#include <algorithm>

namespace posecast {

size_t DepthFrame::valid_count() const {
  return static_cast<size_t>(std::count(valid.begin(), valid.end(), uint8_t{1}));
}

void DepthFrame::Resize(int w, int h) {
  width = w;
  height = h;
  const size_t n = pixel_count();
  depth_m.assign(n, 0.f);
  range_m.assign(n, 0.f);
  amplitude.assign(n, 0.f);
  valid.assign(n, 0);
  body_part.assign(n, 0);
  hit_kind.assign(n, 0);
}

}  // namespace posecast
