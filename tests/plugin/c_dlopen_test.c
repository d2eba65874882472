/* Loads the built plug-in from plain C99 with dlopen() alone (no loader), renders one frame of a
 * tiny scenario and walks a few entry points through bad arguments. Exit 0 = pass. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "posecast/plugin/posecast_plugin.h"

static int failures = 0;
#define CHECK(cond)                                                            \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                              \
    }                                                                          \
  } while (0)

static const char* kYaml =
    "schema_version: 1\nname: c-test\nseed: 5\nframes: 2\n"
    "bodies: [{name: male, file: bodies/quaternius-human-male.glb}]\n"
    "clips: [{file: mocap/cmu-3dsmax/131_01.bvh, action: walk}]\n"
    "sensors: [{name: s, preset: sr4000, pose: {position: [0, -2.5, 1], look_at: [0, 0, 1]}}]\n";

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s PLUGIN\n", argv[0]);
    return 2;
  }
  void* handle = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (handle == NULL) {
    fprintf(stderr, "dlopen: %s\n", dlerror());
    return 1;
  }
  union {
    void* object;
    posecast_plugin_query_fn query;
  } sym;
  sym.object = dlsym(handle, POSECAST_PLUGIN_QUERY_SYMBOL);
  CHECK(sym.object != NULL);
  if (sym.object == NULL) return 1;
  /* hidden internals: nothing else resolves */
  CHECK(dlsym(handle, "_ZN8posecast10SimulationD1Ev") == NULL);
  CHECK(sym.query(0x20000u) == NULL);
  const posecast_plugin* api = sym.query(POSECAST_PLUGIN_ABI_VERSION);
  CHECK(api != NULL);
  if (api == NULL) return 1;
  CHECK(api->struct_size == sizeof(posecast_plugin));
  CHECK(POSECAST_HAS_FIELD(api, posecast_plugin, last_error));
  CHECK(POSECAST_ABI_MAJOR_OF(api->abi_version) == 1);

  char message[1024];
  posecast_instance* sim = NULL;
  posecast_kv bad[1] = {{"seed", "seven"}};
  CHECK(api->create(bad, 1, &sim, message, sizeof(message)) == POSECAST_ERROR_INVALID_ARGUMENT);
  CHECK(sim == NULL && strstr(message, "'seed'") != NULL);

  posecast_kv config[1] = {{"scenario_yaml", kYaml}};
  CHECK(api->create(config, 1, &sim, message, sizeof(message)) == POSECAST_OK);
  if (sim == NULL) {
    fprintf(stderr, "create: %s\n", message);
    return 1;
  }
  posecast_instance_info info;
  memset(&info, 0, sizeof(info));
  info.struct_size = sizeof(info);
  CHECK(api->get_info(sim, &info) == POSECAST_OK);
  CHECK(info.width == 176 && info.height == 144 && info.frame_count == 2);

  const size_t n = (size_t)info.width * (size_t)info.height;
  float* depth = calloc(n, sizeof(float));
  uint8_t* labels = calloc(n, 1);
  posecast_frame frame;
  memset(&frame, 0, sizeof(frame));
  frame.struct_size = sizeof(frame);
  frame.pixel_capacity = n;
  frame.depth_m = depth;
  frame.body_part = labels;
  CHECK(api->set_frame(sim, 2) == POSECAST_ERROR_INVALID_ARGUMENT);
  CHECK(strstr(api->last_error(sim), "set_frame") != NULL);
  CHECK(api->set_frame(sim, 1) == POSECAST_OK);
  CHECK(api->render(sim, &frame) == POSECAST_OK);
  CHECK(strcmp(api->last_error(sim), "") == 0);
  /* the person stands 2.5 m in front: body pixels in the middle column read 2-3 m */
  size_t body = 0;
  for (size_t i = 0; i < n; ++i)
    if (labels[i] != 0) {
      ++body;
      CHECK(depth[i] == 0.0f || (depth[i] > 1.8f && depth[i] < 3.2f));
    }
  CHECK(body > 1000);
  CHECK(frame.joints_camera_m[2] > 2.0 && frame.joints_camera_m[2] < 3.0); /* head z */
  CHECK(fabs(frame.joints_world_m[1]) < 1.0);
  CHECK(frame.joint_visible[0] == 1);
  frame.pixel_capacity = 10;
  CHECK(api->render(sim, &frame) == POSECAST_ERROR_BUFFER_TOO_SMALL);
  api->destroy(sim);
  free(depth);
  free(labels);
  dlclose(handle);
  if (failures == 0) printf("c_dlopen_test: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
