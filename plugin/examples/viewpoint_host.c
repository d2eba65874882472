/* viewpoint_host: a host in plain C99 that closes ABI 1.4's moving-sensor loop itself.
 *
 *   posecast_viewpoint_host PLUGIN SCENARIO VIEWMODEL [FRAMES] [--mode continuous|discrete]
 *       [--predictor none|constant-velocity|motion-matching] [--no-obstacles]
 *       [--start front|scenario]
 *
 * PLUGIN is the plug-in file ("-" = search POSECAST_PLUGIN_PATH, then the install directory),
 * SCENARIO a scenario YAML file, VIEWMODEL a file of `posecast viewpoint train` (its pose model
 * estimates the joints), FRAMES the number of frames of the first sequence (default: all).
 * Each frame is seen twice, at the same time and with the same noise stream:
 * - adaptive: from the pose suggest_viewpoint() gave after the last frame; at frame 0 from where
 *   posecast viewpoint evaluate starts, 3 m in front of the person at 1 m height looking at the
 *   middle of the body (from frame 0's ground truth), or with --start scenario from the
 *   scenario's own sensor pose: set_sensor_pose, render, estimate, then suggest_viewpoint with
 *   the estimate for the next frame (dt = 1 / fps, the default robot limits, the scenario's
 *   occluders as obstacles unless --no-obstacles; defaults: --mode continuous, --predictor
 *   motion-matching, those of `posecast viewpoint evaluate`);
 * - fixed: from the scenario's own sensor trajectory (set_sensor_pose(NULL)): with a following
 *   sensor in front of the person, the fixed-front baseline.
 * A frame whose depth shows fewer than 200 valid body pixels, or whose estimate fails, is a
 * failure: it counts with the error of the pose last known (as in posecast viewpoint evaluate)
 * and the adaptive run acts on that pose. The error of a frame is the mean distance in metres
 * between the 15 estimated joints and the rendered ground truth (world frame).
 * Prints one line per frame, then each run's mean error, failures and path length, and the
 * relative change of the adaptive mean error against the fixed one.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "posecast/plugin/loader.h"

/* the body pixels a frame needs (ViewpointScorer's min_body_pixels) */
#define MIN_BODY_PIXELS 200

/* one of the two runs over the frames */
typedef struct run {
  const char* name;
  int adaptive;
  int start_front;       /* adaptive: start in front of the person (else the scenario's pose) */
  posecast_pose current; /* adaptive: the pose of the next frame */
  int have_current;
  double known[3 * POSECAST_JOINT_COUNT]; /* the last good estimate */
  int have_known;
  double error_sum;
  int error_frames, failures;
  double travelled_m, last_centre[3];
  int have_centre;
} run;

/* the pose of a camera at `eye` looking along yaw and pitch, image up as near world up as it can
 * be (the robot's SensorState::pose(), CameraPose::LookAt) */
static posecast_pose pose_looking(const double eye[3], double yaw, double pitch) {
  const double f[3] = {cos(pitch) * cos(yaw), cos(pitch) * sin(yaw), sin(pitch)};
  const double fn = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  const double z[3] = {f[0] / fn, f[1] / fn, f[2] / fn};
  /* x = z cross up (world z up; near-vertical axes take world x or y instead) */
  double up[3] = {0, 0, 1};
  if (fabs(z[2]) > 0.999) {
    up[2] = 0;
    up[fabs(z[0]) < 0.9 ? 0 : 1] = 1;
  }
  double x[3] = {z[1] * up[2] - z[2] * up[1], z[2] * up[0] - z[0] * up[2],
                 z[0] * up[1] - z[1] * up[0]};
  const double xn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  for (int k = 0; k < 3; ++k) x[k] /= xn;
  const double y[3] = {z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2],
                       z[0] * x[1] - z[1] * x[0]};
  posecast_pose p;
  memset(&p, 0, sizeof(p));
  p.struct_size = sizeof(p);
  for (int k = 0; k < 3; ++k) {
    p.R[k] = x[k];
    p.R[3 + k] = y[k];
    p.R[6 + k] = z[k];
    p.centre[k] = eye[k];
  }
  return p;
}

/* where posecast viewpoint evaluate starts: `distance_m` in front of the person of `joints`
 * (world, ITOP order) at `height_m`, looking at the middle of the body (the person frame of
 * posecast/viewpoint/viewpoints.h: origin under the hip midpoint, facing perpendicular to the
 * left-minus-right hips and shoulders) */
static posecast_pose front_of(const double* joints, double distance_m, double height_m) {
  enum { kRightShoulder = 2, kLeftShoulder = 3, kRightHip = 9, kLeftHip = 10 };
  const double* j = joints;
  const double ox = 0.5 * (j[3 * kLeftHip] + j[3 * kRightHip]);
  const double oy = 0.5 * (j[3 * kLeftHip + 1] + j[3 * kRightHip + 1]);
  const double lx =
      (j[3 * kLeftHip] - j[3 * kRightHip]) + (j[3 * kLeftShoulder] - j[3 * kRightShoulder]);
  const double ly = (j[3 * kLeftHip + 1] - j[3 * kRightHip + 1]) +
                    (j[3 * kLeftShoulder + 1] - j[3 * kRightShoulder + 1]);
  const double facing = atan2(-lx, ly); /* (left x up) */
  double lo = j[2], hi = j[2];
  for (int k = 1; k < POSECAST_JOINT_COUNT; ++k) {
    lo = fmin(lo, j[3 * k + 2]);
    hi = fmax(hi, j[3 * k + 2]);
  }
  const double aim_z = 0.5 * (fmax(0.0, lo - 0.08) + hi + 0.12);
  const double eye[3] = {ox + distance_m * cos(facing), oy + distance_m * sin(facing), height_m};
  const double d[3] = {ox - eye[0], oy - eye[1], aim_z - eye[2]};
  return pose_looking(eye, atan2(d[1], d[0]), atan2(d[2], hypot(d[0], d[1])));
}

/* frame buffers, sized by the sensor */
typedef struct buffers {
  size_t pixels;
  float* depth;
  uint8_t* valid;
  uint8_t* labels;
} buffers;

static double mean_joint_error(const double* a, const double* b) {
  double sum = 0;
  for (int j = 0; j < POSECAST_JOINT_COUNT; ++j) {
    const double dx = a[3 * j] - b[3 * j], dy = a[3 * j + 1] - b[3 * j + 1],
                 dz = a[3 * j + 2] - b[3 * j + 2];
    sum += sqrt(dx * dx + dy * dy + dz * dz);
  }
  return sum / POSECAST_JOINT_COUNT;
}

static int parse_mode(const char* text, uint32_t* out) {
  if (strcmp(text, "continuous") == 0)
    *out = POSECAST_VIEWPOINT_CONTINUOUS;
  else if (strcmp(text, "discrete") == 0)
    *out = POSECAST_VIEWPOINT_DISCRETE;
  else
    return 0;
  return 1;
}

static int parse_predictor(const char* text, uint32_t* out) {
  if (strcmp(text, "none") == 0)
    *out = POSECAST_PREDICT_NONE;
  else if (strcmp(text, "constant-velocity") == 0)
    *out = POSECAST_PREDICT_CONSTANT_VELOCITY;
  else if (strcmp(text, "motion-matching") == 0)
    *out = POSECAST_PREDICT_MOTION_MATCHING;
  else
    return 0;
  return 1;
}

/* renders frame f for one run, estimates and scores it; the adaptive run then asks for its next
 * pose. Returns 0 on an error that ends the program (message printed), else 1; *error_m is the
 * frame's error (NaN before any good estimate) and *failure whether the frame failed. */
static int step(const posecast_plugin* api, posecast_instance* sim, run* r, int f, double fps,
                const posecast_viewpoint_constraints* limits, const buffers* b, double* error_m,
                int* failure) {
  if (r->adaptive && !r->have_current && r->start_front) {
    /* the ground truth of frame 0 (any pose renders it) places the start */
    posecast_frame truth;
    memset(&truth, 0, sizeof(truth));
    truth.struct_size = sizeof(truth);
    if (api->set_frame(sim, f) != POSECAST_OK || api->set_sensor_pose(sim, NULL) != POSECAST_OK ||
        api->render(sim, &truth) != POSECAST_OK) {
      fprintf(stderr, "viewpoint_host: frame %d: %s\n", f, api->last_error(sim));
      return 0;
    }
    r->current = front_of(truth.joints_world_m, 3.0, 1.0);
    r->have_current = 1;
  }
  posecast_frame frame;
  memset(&frame, 0, sizeof(frame));
  frame.struct_size = sizeof(frame);
  frame.pixel_capacity = b->pixels;
  frame.depth_m = b->depth;
  frame.valid = b->valid;
  frame.body_part = b->labels;
  if (api->set_frame(sim, f) != POSECAST_OK ||
      api->set_sensor_pose(sim, r->adaptive && r->have_current ? &r->current : NULL) !=
          POSECAST_OK ||
      api->render(sim, &frame) != POSECAST_OK) {
    fprintf(stderr, "viewpoint_host: %s frame %d: %s\n", r->name, f, api->last_error(sim));
    return 0;
  }
  if (r->have_centre) {
    const double* c = frame.camera_pose.centre;
    r->travelled_m += sqrt((c[0] - r->last_centre[0]) * (c[0] - r->last_centre[0]) +
                           (c[1] - r->last_centre[1]) * (c[1] - r->last_centre[1]) +
                           (c[2] - r->last_centre[2]) * (c[2] - r->last_centre[2]));
  }
  memcpy(r->last_centre, frame.camera_pose.centre, sizeof(r->last_centre));
  r->have_centre = 1;

  size_t body = 0;
  for (size_t i = 0; i < b->pixels; ++i) body += b->valid[i] && b->labels[i] != 0;
  *failure = 1;
  if (body >= MIN_BODY_PIXELS) {
    double joints[3 * POSECAST_JOINT_COUNT];
    /* NULL pose: the camera pose of the frame just rendered */
    if (api->estimate(sim, b->depth, b->pixels, NULL, joints) == POSECAST_OK) {
      memcpy(r->known, joints, sizeof(joints));
      r->have_known = 1;
      *failure = 0;
    }
  }
  r->failures += *failure;
  *error_m = NAN;
  if (r->have_known) {
    *error_m = mean_joint_error(r->known, frame.joints_world_m);
    r->error_sum += *error_m;
    r->error_frames += 1;
  }
  if (!r->adaptive || !r->have_known) return 1;
  /* where the sensor should be for the next frame */
  posecast_viewpoint_constraints c = *limits;
  c.current = r->have_current ? r->current : frame.camera_pose;
  c.dt_s = 1.0 / fps;
  posecast_pose next;
  memset(&next, 0, sizeof(next));
  next.struct_size = sizeof(next);
  const posecast_status s = api->suggest_viewpoint(sim, r->known, &c, &next);
  if (s != POSECAST_OK) {
    fprintf(stderr, "viewpoint_host: frame %d: %s (%s)\n", f, api->last_error(sim),
            api->status_name(s));
    return 0;
  }
  r->current = next;
  r->have_current = 1;
  return 1;
}

static void summary(const run* r) {
  printf("%-8s  mean joint error %.6f m over %d frames, %d failures, travelled %.3f m\n", r->name,
         r->error_frames ? r->error_sum / r->error_frames : NAN, r->error_frames, r->failures,
         r->travelled_m);
}

static int usage(const char* argv0) {
  fprintf(stderr,
          "usage: %s PLUGIN SCENARIO VIEWMODEL [FRAMES] [--mode continuous|discrete] "
          "[--predictor none|constant-velocity|motion-matching] [--no-obstacles] "
          "[--start front|scenario]\n",
          argv0);
  return 2;
}

int main(int argc, char** argv) {
  const char* positional[4] = {NULL, NULL, NULL, NULL};
  int positional_count = 0;
  posecast_viewpoint_constraints limits;
  memset(&limits, 0, sizeof(limits)); /* 0 = each limit's default */
  limits.struct_size = sizeof(limits);
  limits.mode = POSECAST_VIEWPOINT_CONTINUOUS;
  limits.predictor = POSECAST_PREDICT_MOTION_MATCHING;
  limits.scenario_obstacles = 1;
  int start_front = 1;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--mode") == 0 && i + 1 < argc) {
      if (!parse_mode(argv[++i], &limits.mode)) return usage(argv[0]);
    } else if (strcmp(argv[i], "--predictor") == 0 && i + 1 < argc) {
      if (!parse_predictor(argv[++i], &limits.predictor)) return usage(argv[0]);
    } else if (strcmp(argv[i], "--start") == 0 && i + 1 < argc) {
      ++i;
      if (strcmp(argv[i], "front") != 0 && strcmp(argv[i], "scenario") != 0) return usage(argv[0]);
      start_front = strcmp(argv[i], "front") == 0;
    } else if (strcmp(argv[i], "--no-obstacles") == 0) {
      limits.scenario_obstacles = 0;
    } else if (argv[i][0] == '-' && argv[i][1] == '-') {
      return usage(argv[0]);
    } else if (positional_count < 4) {
      positional[positional_count++] = argv[i];
    } else {
      return usage(argv[0]);
    }
  }
  if (positional_count < 3) return usage(argv[0]);
  int frames = -1;
  if (positional_count == 4) {
    char* end = NULL;
    const long n = strtol(positional[3], &end, 10);
    if (*positional[3] == '\0' || *end != '\0' || n < 1 || n > 1000000) {
      fprintf(stderr, "viewpoint_host: FRAMES must be an integer in [1, 1000000], got '%s'\n",
              positional[3]);
      return 2;
    }
    frames = (int)n;
  }

  char message[8192];
  posecast_loaded_plugin loaded;
  const char* plugin_path = strcmp(positional[0], "-") == 0 ? NULL : positional[0];
  if (posecast_plugin_load(plugin_path, NULL, POSECAST_PLUGIN_ABI_VERSION, &loaded, message,
                           sizeof(message)) != POSECAST_OK) {
    fprintf(stderr, "viewpoint_host: %s\n", message);
    return 1;
  }
  printf("%s\n", message);
  const posecast_plugin* api = loaded.api;
  /* a plug-in older than 1.4 has no viewpoint entry points: check before calling */
  if (!POSECAST_HAS_FIELD(api, posecast_plugin, suggest_viewpoint) ||
      !(api->capabilities & POSECAST_CAP_VIEWPOINT)) {
    fprintf(stderr, "viewpoint_host: the plug-in (ABI %u.%u) cannot suggest viewpoints\n",
            (unsigned)POSECAST_ABI_MAJOR_OF(api->abi_version),
            (unsigned)POSECAST_ABI_MINOR_OF(api->abi_version));
    posecast_plugin_unload(&loaded);
    return 1;
  }

  posecast_kv config[1] = {{"scenario", positional[1]}};
  posecast_instance* sim = NULL;
  posecast_status s = api->create(config, 1, &sim, message, sizeof(message));
  if (s != POSECAST_OK) {
    fprintf(stderr, "viewpoint_host: %s (%s)\n", message, api->status_name(s));
    posecast_plugin_unload(&loaded);
    return 1;
  }
  s = api->load_viewmodel(sim, positional[2]);
  if (s != POSECAST_OK) {
    fprintf(stderr, "viewpoint_host: %s (%s)\n", api->last_error(sim), api->status_name(s));
    api->destroy(sim);
    posecast_plugin_unload(&loaded);
    return 1;
  }
  posecast_instance_info info;
  memset(&info, 0, sizeof(info));
  info.struct_size = sizeof(info);
  api->get_info(sim, &info);
  if (frames < 0 || frames > info.frame_count) frames = info.frame_count;
  printf("viewpoint model %s\n", positional[2]);
  printf("sequence %s: %d x %d pixels, %.1f fps, %d frames; mode %s, predictor %s, %s, start %s\n",
         info.sequence_name, info.width, info.height, info.fps, frames,
         limits.mode == POSECAST_VIEWPOINT_DISCRETE ? "discrete" : "continuous",
         limits.predictor == POSECAST_PREDICT_NONE                ? "none"
         : limits.predictor == POSECAST_PREDICT_CONSTANT_VELOCITY ? "constant-velocity"
                                                                  : "motion-matching",
         limits.scenario_obstacles ? "the scenario's occluders as obstacles" : "no obstacles",
         start_front ? "in front" : "at the scenario's sensor");

  buffers b;
  b.pixels = (size_t)info.width * (size_t)info.height;
  b.depth = malloc(b.pixels * sizeof(float));
  b.valid = malloc(b.pixels);
  b.labels = malloc(b.pixels);
  int status = 0;
  if (b.depth == NULL || b.valid == NULL || b.labels == NULL) {
    fprintf(stderr, "viewpoint_host: cannot allocate the frame buffers\n");
    status = 1;
  }
  run adaptive, fixed;
  memset(&adaptive, 0, sizeof(adaptive));
  memset(&fixed, 0, sizeof(fixed));
  adaptive.name = "adaptive";
  adaptive.adaptive = 1;
  adaptive.start_front = start_front;
  fixed.name = "fixed";
  for (int f = 0; status == 0 && f < frames; ++f) {
    double ea = 0, ef = 0;
    int fa = 0, ff = 0;
    if (!step(api, sim, &adaptive, f, info.fps, &limits, &b, &ea, &fa) ||
        !step(api, sim, &fixed, f, info.fps, &limits, &b, &ef, &ff)) {
      status = 1;
      break;
    }
    const double* at = adaptive.last_centre;
    printf("frame %3d  t %.3f s  adaptive %.6f m%s  fixed %.6f m%s  sensor %.3f %.3f %.3f\n", f,
           f / info.fps, ea, fa ? " (failure)" : "", ef, ff ? " (failure)" : "", at[0], at[1],
           at[2]);
  }
  if (status == 0) {
    summary(&adaptive);
    summary(&fixed);
    const double ma = adaptive.error_frames ? adaptive.error_sum / adaptive.error_frames : NAN;
    const double mf = fixed.error_frames ? fixed.error_sum / fixed.error_frames : NAN;
    printf("relative change %+.2f %% (adaptive against fixed mean joint error)\n",
           100.0 * (ma - mf) / mf);
  }
  free(b.depth);
  free(b.valid);
  free(b.labels);
  api->destroy(sim);
  posecast_plugin_unload(&loaded);
  return status;
}
