/* posecast_plugin.h: the C ABI of the posecast plug-in (libposecast_plugin.so).
 *
 * The plug-in exports one symbol, posecast_plugin_query(). It returns a size-prefixed table of
 * function pointers (posecast_plugin) through which a host creates simulation instances from
 * key-value configuration, poses the sensor, and renders synthetic time-of-flight depth frames
 * with their ground truth. The header is C99 and C++; nothing C++ crosses it.
 *
 * Versions. POSECAST_PLUGIN_ABI_VERSION is (major << 16) | minor; this header is ABI 1.5 (1.0
 * plus load_model() and estimate() in 1.1, plus the sequence's scenario indices and preset in
 * posecast_instance_info in 1.2, plus the action-mixture model's action probabilities in 1.3:
 * model_action_count(), model_action_name(), last_action_votes(), plus the best-viewpoint
 * step of a moving sensor in 1.4: load_viewmodel(), suggest_viewpoint() and the new struct
 * posecast_viewpoint_constraints, plus the occlusion ground truth appended to posecast_frame in
 * 1.5). A new major breaks the layout; a new minor only appends
 * fields at the end of the structs below (or adds new structs). Every struct starts
 * with struct_size: the side that fills it (the plug-in for posecast_plugin, the host for the
 * others) sets it to the sizeof() it was compiled with, and the reader uses a field only when
 * it lies inside struct_size (POSECAST_HAS_FIELD).
 *
 * Frames and units. World: right-handed, Z up, metres, floor at z = 0. Camera: x right, y down,
 * z forward (the optical axis), metres. Pixel (u, v) = (column, row), (0, 0) the centre of the
 * upper-left pixel. Images are row-major: pixel (row, col) is element i = row * width + col.
 * Joint arrays hold the 15 joints in ITOP order (POSECAST_JOINT_NAMES), joint j at elements
 * [3 j, 3 j + 3) (x, y, z) or [2 j, 2 j + 2) (u, v).
 *
 * Errors. Every entry point checks its arguments and returns a posecast_status; nothing
 * throws, aborts or longjmps across the boundary. Instance functions keep a message for
 * last_error(); create() writes its message into a caller buffer. Instances are independent
 * and deterministic: two instances in two threads give the same bytes as one after the other.
 * One instance must not be used by two threads at once.
 */
#ifndef POSECAST_PLUGIN_POSECAST_PLUGIN_H_
#define POSECAST_PLUGIN_POSECAST_PLUGIN_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define POSECAST_PLUGIN_ABI_MAJOR 1
#define POSECAST_PLUGIN_ABI_MINOR 5
#define POSECAST_PLUGIN_ABI_VERSION \
  ((uint32_t)(((uint32_t)POSECAST_PLUGIN_ABI_MAJOR << 16) | (uint32_t)POSECAST_PLUGIN_ABI_MINOR))
#define POSECAST_ABI_MAJOR_OF(v) ((uint32_t)(v) >> 16)
#define POSECAST_ABI_MINOR_OF(v) ((uint32_t)(v)&0xffffu)

/* The name of the one exported symbol, for dlsym(). */
#define POSECAST_PLUGIN_QUERY_SYMBOL "posecast_plugin_query"

/* True when the member lies entirely inside the struct_size the struct's writer reported. */
#define POSECAST_HAS_FIELD(ptr, type, member) \
  ((ptr)->struct_size >= offsetof(type, member) + sizeof(((type*)0)->member))

#define POSECAST_JOINT_COUNT 15
/* Joint names in ITOP order: the index of a joint in every joint array. */
#define POSECAST_JOINT_NAMES                                                                       \
  {                                                                                                \
    "head", "neck", "right_shoulder", "left_shoulder", "right_elbow", "left_elbow", "right_wrist", \
        "left_wrist", "hip_centre", "right_hip", "left_hip", "right_knee", "left_knee",            \
        "right_ankle", "left_ankle"                                                                \
  }

/* ABI 1.5: body parts, the index of posecast_frame.part_pixels and part_occluded (the Fig. 3.10
 * numbering of body_part: 1 torso, 2 head, 3 left shoulder, 4 left upper arm, 5 left lower arm,
 * 6-8 the right arm, 9 left hip, 10 left upper leg, 11 left lower leg, 12-14 the right leg; 0
 * unused). */
#define POSECAST_BODY_PART_COUNT 15

/* ABI 1.5: values of posecast_frame.occlusion_mask. */
#define POSECAST_MASK_NONE 0u           /* no body on the pixel's ray */
#define POSECAST_MASK_VISIBLE 1u        /* the body is seen */
#define POSECAST_MASK_SELF_OCCLUDING 2u /* the body is seen and hides more of itself behind */
#define POSECAST_MASK_OCCLUDER_BASE 3u  /* 3 + k: occluder k hides the body (capped at 255) */

/* ABI 1.5: values of posecast_frame.joint_occlusion: why a joint is or is not seen. */
#define POSECAST_JOINT_VISIBLE 0u     /* its body part's surface is seen at its pixel */
#define POSECAST_JOINT_OCCLUDER 1u    /* an occluder hides it */
#define POSECAST_JOINT_SELF 2u        /* the body's own surface lies more than 0.15 m in front */
#define POSECAST_JOINT_OUT_OF_VIEW 3u /* behind the camera, outside the image, or no body there */

/* Status codes. 0 is success; the message (last_error() or create()'s buffer) says the rest. */
typedef int32_t posecast_status;
#define POSECAST_OK 0
#define POSECAST_ERROR_INVALID_ARGUMENT 1 /* NULL, out-of-range value, unknown key, bad size */
#define POSECAST_ERROR_NOT_FOUND 2        /* a missing file */
#define POSECAST_ERROR_IO 3               /* the operating system refused a read or write */
#define POSECAST_ERROR_UNSUPPORTED 4      /* e.g. an ABI version this plug-in cannot serve */
#define POSECAST_ERROR_INTERNAL 5         /* an unexpected failure inside the plug-in */
#define POSECAST_ERROR_BUFFER_TOO_SMALL 6 /* a caller buffer holds fewer than width*height */
/* estimate(): the frame holds no person: after pre-processing, too few points or a cloud no
 * person's shape fits (an empty, a one-pixel or a noise frame); nothing is written. A host that
 * predates the code sees a failure, as for any other nonzero status. */
#define POSECAST_ERROR_NO_PERSON 7

/* Capability bits of posecast_plugin.capabilities. */
#define POSECAST_CAP_DEPTH 0x1u        /* render(): depth_m, range_m, amplitude, valid */
#define POSECAST_CAP_LABELS 0x2u       /* render(): body_part labels */
#define POSECAST_CAP_GROUND_TRUTH 0x4u /* render(): joints, visibility, occluded fraction */
#define POSECAST_CAP_SENSOR_POSE 0x8u  /* set_sensor_pose() */
#define POSECAST_CAP_TRAJECTORY 0x10u  /* the scenario's sensor trajectories drive the pose */
#define POSECAST_CAP_IDEAL 0x20u       /* render(): ideal_* noise-free geometry buffers */
#define POSECAST_CAP_ESTIMATE 0x40u    /* ABI 1.1: load_model() and estimate() */
#define POSECAST_CAP_VIEWPOINT 0x80u   /* ABI 1.4: load_viewmodel() and suggest_viewpoint() */

/* An opaque simulation instance. */
typedef struct posecast_instance posecast_instance;

/* One configuration key the plug-in accepts in create(). Strings are owned by the plug-in and
 * live until it is unloaded. */
typedef struct posecast_config_key {
  uint32_t struct_size;      /* set by the host to sizeof(posecast_config_key) */
  const char* name;          /* e.g. "scenario", "sensor.fov_x_deg" */
  const char* type;          /* "path", "string", "int", "uint64", "number", "bool", "enum" */
  const char* default_value; /* as text; "" = none / taken from the scenario or preset */
  const char* unit;          /* e.g. "m", "degrees", "Hz"; "" when unitless */
  const char* help;          /* one sentence, with the accepted range */
} posecast_config_key;

/* One key = value pair of create(). Both strings are read during the call only. */
typedef struct posecast_kv {
  const char* key;
  const char* value;
} posecast_kv;

/* A sensor pose: R rotates world vectors into the camera frame (its rows are the camera's x, y,
 * z axes in world coordinates), centre is the camera centre in world metres: x_camera =
 * R (x_world - centre). R must be a rotation (orthonormal, det +1, to 1e-6). */
typedef struct posecast_pose {
  uint32_t struct_size; /* set by the host to sizeof(posecast_pose) */
  double R[9];          /* row-major, R[3 r + c] */
  double centre[3];     /* metres, world */
} posecast_pose;

/* What an instance renders, written by get_info(). */
typedef struct posecast_instance_info {
  uint32_t struct_size;        /* set by the host to sizeof(posecast_instance_info) */
  int32_t width, height;       /* image size in pixels of the selected sequence's sensor */
  int32_t sequence_count;      /* sequences of the scenario (clips x bodies x sensors) */
  int32_t sequence;            /* the selected sequence, [0, sequence_count) */
  int32_t frame_count;         /* frames of the selected sequence */
  double fps;                  /* frames per second of the selected sequence */
  double fx, fy, cx, cy, skew; /* intrinsics in pixels (Eq. 2.8) */
  uint64_t seed;               /* the run's seed */
  const char* sequence_name;   /* "<body>_<clip>_<sensor>"; valid until the next call */
  const char* action;          /* the clip's action label; valid until the next call */
  /* ---- ABI 1.2: appended; written only when they lie inside struct_size. A 1.0 / 1.1 plug-in
   * leaves them as the host set them: read them only when POSECAST_ABI_MINOR_OF(
   * table->abi_version) >= 2. ---- */
  int32_t body_index;        /* the sequence's body: index into the scenario's bodies list */
  int32_t clip_index;        /* its clip: index into the scenario's clips list */
  int32_t sensor_index;      /* its sensor: index into the scenario's sensors list */
  const char* sensor_preset; /* the sensor's preset name, e.g. "sr4000"; valid until next call */
} posecast_instance_info;

/* One rendered frame. The host sets struct_size, the buffer pointers and pixel_capacity; the
 * plug-in writes the rest. Each non-NULL buffer must hold pixel_capacity >= width * height
 * elements (else POSECAST_ERROR_BUFFER_TOO_SMALL and nothing is written); a NULL buffer is
 * skipped. Pixel i = row * width + col. */
typedef struct posecast_frame {
  uint32_t struct_size;     /* set by the host to sizeof(posecast_frame) */
  uint64_t pixel_capacity;  /* elements in each non-NULL buffer below */
  float* depth_m;           /* reported camera-frame z, metres; 0 where invalid */
  float* range_m;           /* reported radial distance, metres; 0 where invalid */
  float* amplitude;         /* measured return amplitude, relative (1 = reference target) */
  uint8_t* valid;           /* 1 where depth_m holds a reading, else 0 */
  uint8_t* body_part;       /* body part (Fig. 3.10 numbering, 1..14) of the return; 0 = none */
  uint8_t* hit_kind;        /* what the reading came from: 0 nothing, 1 body, 2 occluder */
  float* ideal_depth_m;     /* noise-free camera-frame z at the pixel centre; 0 = no hit */
  uint8_t* ideal_hit_kind;  /* noise-free: what the pixel centre's ray hits (as hit_kind) */
  uint8_t* ideal_body_part; /* noise-free: body part at the pixel centre; 0 = none */

  /* written by render() */
  int32_t width, height;
  int32_t sequence, frame;   /* frame = the noise stream index (see set_frame / set_time) */
  double time_s;             /* seconds since the sequence's first frame */
  posecast_pose camera_pose; /* the pose the frame was rendered from */
  double joints_world_m[3 * POSECAST_JOINT_COUNT];  /* world frame, metres */
  double joints_camera_m[3 * POSECAST_JOINT_COUNT]; /* camera frame, metres */
  double joints_pixel[2 * POSECAST_JOINT_COUNT];    /* (u, v); NaN behind the camera */
  uint8_t joint_visible[POSECAST_JOINT_COUNT];      /* 1 = projects onto its own surface */
  double occluded_fraction;                         /* body pixels hidden by occluders, [0, 1] */
  /* ---- ABI 1.5: appended; read and written only when they lie inside struct_size (a 1.4 host's
   * struct ends at occluded_fraction and is accepted as before). A 1.4 or older plug-in leaves
   * them as the host set them: read them only when POSECAST_ABI_MINOR_OF(table->abi_version)
   * >= 5. occlusion_mask and amodal_part are host buffers like those above (pixel_capacity
   * elements, NULL = skipped). ---- */
  uint8_t* occlusion_mask; /* per pixel: POSECAST_MASK_* (k counts the scenario's occluders of
                              the sequence, then those placed for the frame, in order) */
  uint8_t joint_occlusion[POSECAST_JOINT_COUNT];   /* POSECAST_JOINT_*; 0 exactly when visible */
  float joint_part_occluded[POSECAST_JOINT_COUNT]; /* hidden share of the joint's body part:
                                                      head and neck the head, hip_centre the
                                                      torso, elbows and knees the upper limb,
                                                      wrists and ankles the lower, [0, 1] */
  double occlusion_target;   /* the fraction the scenario's occlusion block aimed at; NaN without */
  uint8_t* amodal_part;      /* per pixel: the body part it would see without occluders; 0 = none */
  const char* occluder_kind; /* the occluder kind placed for the target ("box", "cylinder",
                                "wall", "doorframe", "furniture", "person"), "" = none; valid
                                until the next render() or destroy() */
  int32_t part_pixels[POSECAST_BODY_PART_COUNT]; /* each part's pixels without occluders */
  float part_occluded[POSECAST_BODY_PART_COUNT]; /* their share occluders hide; 0 without pixels */
} posecast_frame;

/* ABI 1.4: values of posecast_viewpoint_constraints.mode. */
#define POSECAST_VIEWPOINT_CONTINUOUS 0u /* the interpolated minimum over azimuth and distance */
#define POSECAST_VIEWPOINT_DISCRETE 1u   /* the grid candidate of least error */
/* ABI 1.4: values of posecast_viewpoint_constraints.predictor: how the pose horizon_s ahead (the
 * viewpoint model's horizon) is forecast from the estimates. */
#define POSECAST_PREDICT_NONE 0u              /* the latest estimate itself */
#define POSECAST_PREDICT_CONSTANT_VELOCITY 1u /* each joint at its velocity over the last 5 */
#define POSECAST_PREDICT_MOTION_MATCHING 2u   /* the estimate matched in the model's motion */

/* ABI 1.4: what suggest_viewpoint() needs besides the estimate: where the sensor is, the time to
 * the next frame, the robot's limits and the obstacles. The host sets every field (memset the
 * struct to 0 and set struct_size, current and dt_s for the defaults). A limit of 0 takes the
 * default named beside it (those of posecast viewpoint evaluate); a negative or non-finite limit
 * is POSECAST_ERROR_INVALID_ARGUMENT. Obstacles are floor footprints: the sensor keeps
 * clearance_m outside each axis-aligned box [x_lo, x_hi] x [y_lo, y_hi] (world metres). */
typedef struct posecast_viewpoint_constraints {
  uint32_t struct_size; /* set by the host to sizeof(posecast_viewpoint_constraints) */
  uint32_t mode;        /* POSECAST_VIEWPOINT_CONTINUOUS or POSECAST_VIEWPOINT_DISCRETE */
  uint32_t predictor;   /* POSECAST_PREDICT_NONE, _CONSTANT_VELOCITY or _MOTION_MATCHING */
  /* 1 = the footprints of the selected sequence's occluders are obstacles too (as in posecast
   * viewpoint evaluate); 0 = only obstacles_xy */
  uint32_t scenario_obstacles;
  posecast_pose current; /* the sensor's pose now (a rotation, as set_sensor_pose() takes) */
  double dt_s;           /* seconds to the next frame, > 0 (1 / fps for a host stepping frames) */
  double max_speed_mps;  /* the sensor's linear speed; 0 = 1.5 m/s */
  double max_turn_dps;   /* the angular speed of its yaw and of its pitch; 0 = 120 degrees/s */
  double min_distance_m; /* horizontal distance kept to the person; 0 = 1.5 m */
  double min_height_m;   /* the sensor's height band above the floor; 0 = 0.3 m */
  double max_height_m;   /* 0 = 2.0 m; the band must not be empty */
  double clearance_m;    /* distance kept to obstacles' footprints; 0 = 0.3 m */
  /* metres of estimation error a viewpoint must gain per metre of travel to it (viewpoint
   * evaluate's --travel-cost); 0 = 0.02 (1e-9 for practically none) */
  double travel_cost;
  const double* obstacles_xy; /* obstacle_count boxes, 4 doubles each: x_lo, y_lo, x_hi, y_hi */
  uint32_t obstacle_count;    /* 0 = none (obstacles_xy may then be NULL) */
} posecast_viewpoint_constraints;

/* The function table. All entry points are safe to call with any argument values. */
typedef struct posecast_plugin {
  uint32_t struct_size;  /* sizeof(posecast_plugin) of the plug-in's build */
  uint32_t abi_version;  /* (major << 16) | minor of the plug-in's build */
  const char* name;      /* "posecast" */
  const char* version;   /* the plug-in's own version, e.g. "0.1.0" */
  uint64_t capabilities; /* POSECAST_CAP_* bits */

  /* A short name of a status code, e.g. "invalid argument"; never NULL. */
  const char* (*status_name)(posecast_status status);

  /* Configuration keys: their number, and key `index` in [0, count) written to *out. The list
   * holds fixed keys and one "sensor.<key>" per sensor preset key. */
  uint32_t (*config_key_count)(void);
  posecast_status (*config_key)(uint32_t index, posecast_config_key* out);

  /* Creates an instance from `count` key-value pairs (keys from config_key(); each at most
   * once; count 0 = the shipped default scenario). On failure *out is NULL and, when `error` is
   * not NULL, a NUL-terminated message naming the key is written into error[0, error_size). */
  posecast_status (*create)(const posecast_kv* config, uint32_t count, posecast_instance** out,
                            char* error, size_t error_size);
  /* Destroys an instance; NULL is a no-op. */
  void (*destroy)(posecast_instance* instance);

  /* Describes the selected sequence (sizes needed for render()'s buffers). */
  posecast_status (*get_info)(posecast_instance* instance, posecast_instance_info* out);
  /* Selects sequence `sequence` in [0, sequence_count) and frame 0. */
  posecast_status (*set_sequence)(posecast_instance* instance, int32_t sequence);
  /* Sets the time to frame `frame` in [0, frame_count): time_s = frame / fps, noise stream =
   * frame. This is exactly what `posecast generate` writes as frame `frame`. */
  posecast_status (*set_frame)(posecast_instance* instance, int32_t frame);
  /* Sets the simulation time in seconds. The noise stream is the nearest frame index,
   * floor(time_s * fps + 0.5). Times past the sequence's last frame are valid: the clip plays on
   * to its own end and then holds its last pose (it is clamped, as set_frame never needs), while
   * the sensor's trajectory and the noise stream go on with the time. A time below 0, NaN,
   * infinite, or past INT32_MAX / fps (the last noise stream) is rejected with
   * POSECAST_ERROR_INVALID_ARGUMENT and a message naming time_s and the valid range; the
   * instance keeps its time. */
  posecast_status (*set_time)(posecast_instance* instance, double time_s);
  /* Puts the sensor at `pose` for the following frames; NULL hands it back to the scenario's
   * trajectory. */
  posecast_status (*set_sensor_pose)(posecast_instance* instance, const posecast_pose* pose);
  /* Renders the frame at the current time and pose into `frame` (see posecast_frame). */
  posecast_status (*render)(posecast_instance* instance, posecast_frame* frame);
  /* The message of the instance's last failed call ("" after a success); valid until the next
   * call on the instance. Never NULL; for a NULL instance, a fixed message. */
  const char* (*last_error)(const posecast_instance* instance);

  /* ---- ABI 1.1: appended; a host reads them only when POSECAST_HAS_FIELD(table,
   * posecast_plugin, <field>) holds (a 1.0 plug-in's table ends at last_error). ---- */

  /* Loads the model file at `path` (written by `posecast train`: a k-NN, SVM or AMM model of VISH,
   * VFH or AGEX features, posecast/estimators/model_file.h) for the instance, replacing any
   * model loaded before. A missing file is POSECAST_ERROR_NOT_FOUND; a damaged file or one of
   * another format version fails with a message naming the file; on failure the instance keeps
   * no model. */
  posecast_status (*load_model)(posecast_instance* instance, const char* path);
  /* Estimates the 15 joints of one depth frame of the instance's selected sensor with the loaded
   * model. depth_m: camera-frame z in metres, row-major (i = row * width + col), 0 or non-finite
   * = no reading, pixel_count >= width * height elements (as render() writes them; else
   * POSECAST_ERROR_BUFFER_TOO_SMALL). camera_pose: the pose the frame was seen from; NULL = the
   * camera_pose of the instance's last render(), which must come after the last set_sequence,
   * set_frame, set_time or set_sensor_pose. joints_world_m: 45 doubles written with the joints
   * in ITOP order (POSECAST_JOINT_NAMES), world frame, metres, joint j at [3 j, 3 j + 3); left
   * untouched on failure. No model loaded is POSECAST_ERROR_INVALID_ARGUMENT. ABI 1.4: while a
   * viewpoint model is loaded (load_viewmodel()), the joints are also anchored at the view. */
  posecast_status (*estimate)(posecast_instance* instance, const float* depth_m,
                              uint64_t pixel_count, const posecast_pose* camera_pose,
                              double joints_world_m[3 * POSECAST_JOINT_COUNT]);

  /* ---- ABI 1.3: appended; read them only when POSECAST_HAS_FIELD(table, posecast_plugin,
   * <field>) holds. estimate() itself does not change with the model inside. ---- */

  /* The actions the loaded model classifies: an action-mixture model's (VISH:amm,
   * VISH:amm+kinematic) or its networks' (VISH:nn-amm, VISH:nnd-amm) count, 0 for k-NN and SVM
   * models and when no model is loaded. */
  uint32_t (*model_action_count)(const posecast_instance* instance);
  /* The name of action `index` in [0, model_action_count()), e.g. "walk"; NULL out of range.
   * Valid until the next load_model() or destroy(). */
  const char* (*model_action_name)(const posecast_instance* instance, uint32_t index);
  /* The action probabilities g_a (dissertation Eq. 3.6: the share of the bagged trees voting
   * each action; for NN-AMM and NND-AMM the action layer's p(a | x)) of the last successful
   * estimate(), in model_action_name() order, written to
   * votes[0, model_action_count()). capacity below the count is
   * POSECAST_ERROR_BUFFER_TOO_SMALL; a model without actions, or no estimate() since the last
   * load_model(), is POSECAST_ERROR_INVALID_ARGUMENT. Nothing is written on failure. */
  posecast_status (*last_action_votes)(posecast_instance* instance, double* votes,
                                       uint32_t capacity);

  /* ---- ABI 1.4: appended; read them only when POSECAST_HAS_FIELD(table, posecast_plugin,
   * <field>) holds and capabilities & POSECAST_CAP_VIEWPOINT. ---- */

  /* Loads the viewpoint model at `path` (written by `posecast viewpoint train`,
   * posecast/viewpoint/view_model.h) and makes the pose model embedded in it the instance's
   * model, as load_model() would: estimate(), model_action_count() and last_action_votes() use
   * it from then on, and estimate() moves its joints rigidly so that their centroid lies where
   * the view's point cloud says, less the model's anchor offset (AnchorEstimate,
   * posecast/viewpoint/viewpoint_loop.h), as the viewpoint model's training and posecast
   * viewpoint evaluate place estimates. Replaces any model and viewpoint model loaded before and
   * clears the pose history of suggest_viewpoint(). A missing file is POSECAST_ERROR_NOT_FOUND; a
   * damaged file, one of another format version or one whose embedded pose model is damaged fails
   * with a message naming the file; on failure the instance keeps neither a model nor a viewpoint
   * model (as load_model() keeps no model). A later load_model() drops the viewpoint model: its
   * errors were measured with its own pose model. */
  posecast_status (*load_viewmodel)(posecast_instance* instance, const char* path);
  /* Writes to *pose_out the sensor pose for the next frame: one step of the robot towards the
   * viewpoint the loaded viewpoint model chooses for the person, the decision of posecast
   * viewpoint evaluate's continuous-best and discrete-best policies. estimate_world_m: the
   * latest estimate, as estimate() wrote it (45 finite doubles, ITOP order, world metres); on a
   * frame whose estimate failed, pass the last good one again (the loop acts on the pose it last
   * knew). The step: the pose horizon_s ahead is predicted (constraints->predictor); the model
   * maps it to its errors over the viewpoints around the predicted person (mode) and the least
   * among those whose position keeps the limits and obstacles, with travel_cost added per metre
   * from the sensor, is the target (none allowed = stay where it is); the sensor moves from
   * constraints->current towards the target by at most max_speed_mps * dt_s (along the arc
   * around the person from its bearing and distance to the target's, else that step turned up
   * to 90 degrees about the vertical, else it stays or, when the person is closer than
   * min_distance_m, backs away; distances to the person from
   * the estimate's person, under the hip midpoint), and turns its yaw and pitch each by at most
   * max_turn_dps * dt_s towards the predicted person's aim point. pose_out's optical axis is the
   * new yaw and pitch with image up as near world up as it can be (current's roll is dropped).
   * The constant-velocity predictor fits the estimates of this and the last 4 calls against the
   * instance's time (set_frame() / set_time()): a call at the time of the last recorded one
   * replaces it, an estimate equal to the last recorded one is not recorded again, a time
   * earlier than the last recorded one restarts the history, and set_sequence() and
   * load_viewmodel() clear it. No viewpoint model loaded, a NULL pointer, a non-finite joint, a
   * struct_size below ABI 1.4's (constraints) or 1.0's (current, pose_out), a current pose that
   * is not a rotation, dt_s <= 0 and bad limits, modes, predictors or obstacles are
   * POSECAST_ERROR_INVALID_ARGUMENT, with *pose_out and the history left untouched. */
  posecast_status (*suggest_viewpoint)(posecast_instance* instance,
                                       const double estimate_world_m[3 * POSECAST_JOINT_COUNT],
                                       const posecast_viewpoint_constraints* constraints,
                                       posecast_pose* pose_out);
} posecast_plugin;

/* The exported query. Returns the plug-in's table, or NULL when the host's major ABI version
 * (host_abi_version >> 16) differs from the plug-in's. The table lives until unload. The host
 * must also check table->abi_version (the loader in posecast/plugin/loader.h does). */
typedef const posecast_plugin* (*posecast_plugin_query_fn)(uint32_t host_abi_version);

#if defined(_WIN32)
#define POSECAST_PLUGIN_EXPORT __declspec(dllexport)
#else
#define POSECAST_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

POSECAST_PLUGIN_EXPORT const posecast_plugin* posecast_plugin_query(uint32_t host_abi_version);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* POSECAST_PLUGIN_POSECAST_PLUGIN_H_ */
