/* Compiled with -std=c99 -pedantic-errors -Werror: the public headers are plain C99. */
#include "posecast/plugin/loader.h"
#include "posecast/plugin/posecast_plugin.h"

static const char* const kNames[POSECAST_JOINT_COUNT] = POSECAST_JOINT_NAMES;

int posecast_header_c99_check(const posecast_plugin* api) {
  posecast_frame frame;
  frame.struct_size = (uint32_t)sizeof(frame);
  return (int)POSECAST_HAS_FIELD(api, posecast_plugin, last_error) + (kNames[0] != 0) +
         (int)POSECAST_HAS_FIELD(&frame, posecast_frame, occluded_fraction);
}
