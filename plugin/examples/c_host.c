/* c_host: a posecast host in plain C99.
 *
 * Loads the plug-in (explicit path, else POSECAST_PLUGIN_PATH, else the install directory),
 * configures an SR4000 orbiting a walking person behind a box (inline scenario YAML), steps
 * the frames and writes each depth frame as a 16-bit binary PGM of millimetres (0 = invalid;
 * the same rounding as posecast generate's depth PNGs) with its joints in a CSV.
 *
 *   posecast_c_host [--plugin FILE] [--out DIR] [--frames N] [--seed S] [--model FILE]
 *                   [--print-scenario]
 *
 * --model FILE (ABI 1.1) loads a model written by `posecast train` and prints, per frame, the
 * mean distance in metres between the model's 15 estimated joints and the frame's ground truth
 * (world frame).
 * --print-scenario prints the inline scenario and exits (the tests render it directly).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "posecast/plugin/loader.h"

static const char* kScenarioYaml =
    "schema_version: 1\n"
    "name: c-host-orbit\n"
    "seed: 2016\n"
    "bodies:\n"
    "  - {name: male, file: bodies/quaternius-human-male.glb}\n"
    "clips:\n"
    "  - {file: mocap/cmu-3dsmax/131_01.bvh, action: walk}\n"
    "sensors:\n"
    "  - name: orbit\n"
    "    preset: sr4000\n"
    "    trajectory: {type: orbit, centre: [0, 0, 0.95], radius_m: 3.0, height_m: 1.1,\n"
    "                 speed_deg_s: 30, start_deg: -90}\n"
    "occluders:\n"
    "  - {type: box, name: crate, position: [0.1, -1.5, 0.45], size_m: [0.8, 0.3, 0.9]}\n";

/* writes a 16-bit PGM (big-endian samples, as the format requires) under a temporary name */
static int write_pgm16(const char* path, int width, int height, const float* depth_m) {
  char tmp[4200];
  snprintf(tmp, sizeof(tmp), "%s.tmp", path);
  FILE* f = fopen(tmp, "wb");
  if (f == NULL) return 0;
  int ok = fprintf(f, "P5\n%d %d\n65535\n", width, height) > 0;
  for (long i = 0; ok && i < (long)width * height; ++i) {
    const double mm = floor((double)depth_m[i] * 1000.0 + 0.5);
    const unsigned v = (isfinite(mm) && mm > 0 && mm <= 65535) ? (unsigned)mm : 0u;
    const unsigned char be[2] = {(unsigned char)(v >> 8), (unsigned char)(v & 0xff)};
    ok = fwrite(be, 1, 2, f) == 2;
  }
  ok = (fclose(f) == 0) && ok;
  if (!ok || rename(tmp, path) != 0) {
    remove(tmp);
    return 0;
  }
  return 1;
}

int main(int argc, char** argv) {
  const char* plugin_path = NULL;
  const char* out_dir = ".";
  const char* seed = NULL;
  const char* model_path = NULL;
  int frames = 100;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--plugin") == 0 && i + 1 < argc) {
      plugin_path = argv[++i];
    } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (strcmp(argv[i], "--frames") == 0 && i + 1 < argc) {
      frames = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      seed = argv[++i];
    } else if (strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
      model_path = argv[++i];
    } else if (strcmp(argv[i], "--print-scenario") == 0) {
      fputs(kScenarioYaml, stdout);
      return 0;
    } else {
      fprintf(stderr,
              "usage: %s [--plugin FILE] [--out DIR] [--frames N] [--seed S] [--model FILE] "
              "[--print-scenario]\n",
              argv[0]);
      return 2;
    }
  }

  char message[8192];
  posecast_loaded_plugin loaded;
  if (posecast_plugin_load(plugin_path, NULL, POSECAST_PLUGIN_ABI_VERSION, &loaded, message,
                           sizeof(message)) != POSECAST_OK) {
    fprintf(stderr, "c_host: %s\n", message);
    return 1;
  }
  printf("%s\n", message);
  const posecast_plugin* api = loaded.api;

  posecast_kv config[2] = {{"scenario_yaml", kScenarioYaml}, {"seed", seed}};
  posecast_instance* sim = NULL;
  posecast_status s = api->create(config, seed ? 2u : 1u, &sim, message, sizeof(message));
  if (s != POSECAST_OK) {
    fprintf(stderr, "c_host: %s (%s)\n", message, api->status_name(s));
    posecast_plugin_unload(&loaded);
    return 1;
  }
  if (model_path != NULL) {
    /* a 1.0 plug-in's table ends before load_model: check before calling */
    if (!POSECAST_HAS_FIELD(api, posecast_plugin, estimate) ||
        !(api->capabilities & POSECAST_CAP_ESTIMATE)) {
      fprintf(stderr, "c_host: the plug-in (ABI %u.%u) cannot estimate poses\n",
              (unsigned)POSECAST_ABI_MAJOR_OF(api->abi_version),
              (unsigned)POSECAST_ABI_MINOR_OF(api->abi_version));
      api->destroy(sim);
      posecast_plugin_unload(&loaded);
      return 1;
    }
    s = api->load_model(sim, model_path);
    if (s != POSECAST_OK) {
      fprintf(stderr, "c_host: %s (%s)\n", api->last_error(sim), api->status_name(s));
      api->destroy(sim);
      posecast_plugin_unload(&loaded);
      return 1;
    }
    printf("model %s\n", model_path);
  }
  posecast_instance_info info;
  memset(&info, 0, sizeof(info));
  info.struct_size = sizeof(info);
  api->get_info(sim, &info);
  if (frames > info.frame_count) frames = info.frame_count;
  printf("sequence %s: %d x %d pixels, %.1f fps, %d frames\n", info.sequence_name, info.width,
         info.height, info.fps, frames);

  const size_t pixels = (size_t)info.width * (size_t)info.height;
  float* depth = malloc(pixels * sizeof(float));
  uint8_t* valid = malloc(pixels);
  uint8_t* labels = malloc(pixels);
  char path[4096];
  snprintf(path, sizeof(path), "%s/joints.csv", out_dir);
  FILE* csv = fopen(path, "w");
  int status = 0;
  if (depth == NULL || valid == NULL || labels == NULL || csv == NULL) {
    fprintf(stderr, "c_host: cannot allocate buffers or write %s\n", path);
    status = 1;
  }
  if (csv) fprintf(csv, "frame,time_s,joint,x_cam_m,y_cam_m,z_cam_m,visible\n");

  for (int f = 0; status == 0 && f < frames; ++f) {
    posecast_frame frame;
    memset(&frame, 0, sizeof(frame));
    frame.struct_size = sizeof(frame);
    frame.pixel_capacity = pixels;
    frame.depth_m = depth;
    frame.valid = valid;
    frame.body_part = labels;
    if (api->set_frame(sim, f) != POSECAST_OK || api->render(sim, &frame) != POSECAST_OK) {
      fprintf(stderr, "c_host: frame %d: %s\n", f, api->last_error(sim));
      status = 1;
      break;
    }
    size_t valid_count = 0, body_count = 0;
    for (size_t i = 0; i < pixels; ++i) {
      valid_count += valid[i];
      body_count += labels[i] != 0;
    }
    snprintf(path, sizeof(path), "%s/depth_%06d.pgm", out_dir, f);
    if (!write_pgm16(path, frame.width, frame.height, depth)) {
      fprintf(stderr, "c_host: cannot write %s\n", path);
      status = 1;
      break;
    }
    for (int j = 0; j < POSECAST_JOINT_COUNT; ++j)
      fprintf(csv, "%d,%.6f,%d,%.6f,%.6f,%.6f,%d\n", f, frame.time_s, j,
              frame.joints_camera_m[3 * j], frame.joints_camera_m[3 * j + 1],
              frame.joints_camera_m[3 * j + 2], frame.joint_visible[j]);
    printf("frame %3d  t %.3f s  valid %zu  body %zu  occluded %.3f  head z %.3f m", f,
           frame.time_s, valid_count, body_count, frame.occluded_fraction,
           frame.joints_camera_m[2]);
    if (model_path != NULL) {
      /* NULL pose: the camera pose of the frame just rendered */
      double joints[3 * POSECAST_JOINT_COUNT];
      if (api->estimate(sim, depth, pixels, NULL, joints) != POSECAST_OK) {
        printf("\n");
        fprintf(stderr, "c_host: frame %d: %s\n", f, api->last_error(sim));
        status = 1;
        break;
      }
      double sum = 0;
      for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
        const double* e = joints + 3 * j;
        const double* t = frame.joints_world_m + 3 * j;
        sum += sqrt((e[0] - t[0]) * (e[0] - t[0]) + (e[1] - t[1]) * (e[1] - t[1]) +
                    (e[2] - t[2]) * (e[2] - t[2]));
      }
      printf("  mean joint error %.6f m", sum / POSECAST_JOINT_COUNT);
    }
    printf("\n");
  }
  if (csv && fclose(csv) != 0) status = 1;
  free(depth);
  free(valid);
  free(labels);
  api->destroy(sim);
  posecast_plugin_unload(&loaded);
  return status;
}
