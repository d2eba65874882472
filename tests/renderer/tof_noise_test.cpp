// The ToF sensor model on analytic scenes rendered by the Embree backend.
#include "posecast/renderer/tof_noise.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "posecast/testing/test_scenes.h"

namespace posecast {
namespace {

using testing::CameraRect;
using testing::TestPose;

SensorPreset Sr4000() {
  auto p = LoadSensorPreset("sr4000");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  return *p;
}

// the preset with every effect switched off but the named ones
SensorPreset Only(SensorPreset p, const std::vector<std::string>& on) {
  ToFNoiseParameters& n = p.noise;
  n.vignetting = n.axial = n.mixed_pixels = n.dropout = n.phase_wrapping = n.range_limits =
      n.quantisation = n.wiggling = n.outliers = n.intensity_bias = n.fixed_pattern = n.saturation =
          false;
  for (const std::string& key : on) {
    Status s = ApplySensorOverride("noise." + key, "true", &p);
    EXPECT_TRUE(s.ok()) << s.ToString();
  }
  return p;
}

ToFSensorModel Model(const SensorPreset& p) {
  auto m = ToFSensorModel::Create(p);
  EXPECT_TRUE(m.ok()) << m.status().ToString();
  return *m;
}

Camera CameraOf(const SensorPreset& p) { return Camera{p.intrinsics, TestPose()}; }

// renders subsamples of a scene of occluders and an optional body
std::vector<GeometryFrame> Render(const SensorPreset& p, const std::vector<TriangleMesh>& occ,
                                  int subsamples, const TriangleMesh* body = nullptr) {
  auto r = CreateRenderer(RendererBackend::kEmbree);
  EXPECT_TRUE(r.ok());
  EXPECT_TRUE((*r)->SetOccluders(occ).ok());
  if (body) {
    EXPECT_TRUE((*r)->SetBody(*body).ok());
  }
  RenderOptions opt;
  opt.subsamples = subsamples;
  auto frames = (*r)->RenderSubsamples(CameraOf(p), opt);
  EXPECT_TRUE(frames.ok()) << frames.status().ToString();
  return *frames;
}

TEST(ToFNoise, EverythingOffIsIdeal) {
  const SensorPreset p = Only(Sr4000(), {"mixed_pixels"});
  const auto geometry = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 3);
  auto frame = Model(p).Apply(geometry, 1, 0);
  ASSERT_TRUE(frame.ok()) << frame.status().ToString();
  ASSERT_EQ(frame->valid_count(), frame->pixel_count());
  for (size_t i = 0; i < frame->pixel_count(); ++i) {
    EXPECT_NEAR(frame->depth_m[i], 2.0, 1e-4);
    EXPECT_EQ(frame->hit_kind[i], static_cast<uint8_t>(HitKind::kOccluder));
  }
}

// per-pixel mean and standard deviation of range over `frames` noisy frames
void RangeStats(const ToFSensorModel& m, const std::vector<GeometryFrame>& g, int frames,
                std::vector<double>* mean, std::vector<double>* sd) {
  const size_t n = g[0].pixel_count();
  std::vector<double> s1(n, 0), s2(n, 0);
  for (int f = 0; f < frames; ++f) {
    auto out = m.Apply(g, 7, f);
    ASSERT_TRUE(out.ok());
    for (size_t i = 0; i < n; ++i) {
      s1[i] += out->range_m[i];
      s2[i] += double(out->range_m[i]) * out->range_m[i];
    }
  }
  mean->resize(n);
  sd->resize(n);
  for (size_t i = 0; i < n; ++i) {
    (*mean)[i] = s1[i] / frames;
    (*sd)[i] =
        std::sqrt(std::max(0.0, s2[i] / frames - (*mean)[i] * (*mean)[i]) * frames / (frames - 1));
  }
}

// The data sheet's 4 mm at 2 m (no integration time stated) and the wall measurement's 4.0 mm at
// 1.30 m and 8.5 ms (the preset's anchor, Sr4000Wall) cannot hold at one integration time: the
// shot-noise law meets the data sheet's figure at a longer one, which the SR4000 allows.
TEST(ToFNoise, Sr4000DataSheetSigmaAt2mHoldsAtALongerIntegrationTime) {
  SensorPreset p = Only(Sr4000(), {"axial", "vignetting"});
  ASSERT_TRUE(ApplySensorOverride("noise.reflectivity_occluder", "0.99", &p).ok());
  // sigma falls as 1 / sqrt(t): the time at which the reference target at 2 m reads 4 mm
  const ToFSensorModel at_anchor = Model(p);
  const double a = at_anchor.ReturnAmplitude(HitKind::kOccluder, 2.0, 1.0, 1.0);
  const double sigma = at_anchor.AxialSigma(a);
  EXPECT_GT(sigma, 0.0055);  // 8.5 ms: 6.2 mm at 2 m
  const double t = 0.0085 * (sigma / 0.004) * (sigma / 0.004);
  EXPECT_GT(t, p.integration_time_min_s);
  EXPECT_LT(t, p.integration_time_max_s);
  ASSERT_TRUE(ApplySensorOverride("integration_time_s", std::to_string(t), &p).ok());
  const ToFSensorModel m = Model(p);
  const auto g = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 1);
  std::vector<double> mean, sd;
  RangeStats(m, g, 200, &mean, &sd);
  double var = 0;
  int count = 0;
  for (int y = 72 - 5; y <= 72 + 5; ++y)
    for (int x = 88 - 5; x <= 88 + 5; ++x) {
      var += sd[y * 176 + x] * sd[y * 176 + x];
      ++count;
    }
  EXPECT_NEAR(std::sqrt(var / count), 0.004, 0.0004);
}

TEST(ToFNoise, AxialSigmaMatchesModelOverThePlane) {
  // body reflectivity, vignetting: sigma varies across the image as 1 / A
  SensorPreset p = Only(Sr4000(), {"axial", "vignetting"});
  ASSERT_TRUE(ApplySensorOverride("noise.anchor_sigma_m", "0.01", &p).ok());
  const ToFSensorModel m = Model(p);
  const TriangleMesh plane = CameraRect(TestPose(), -20, 20, -20, 20, 2.0);
  const auto g = Render(p, {}, 1, &plane);
  std::vector<double> mean, sd;
  RangeStats(m, g, 200, &mean, &sd);
  double ratio = 0, bias = 0;
  const size_t n = g[0].pixel_count();
  for (size_t i = 0; i < n; ++i) {
    const double r = g[0].range_m[i];
    const double a =
        m.ReturnAmplitude(HitKind::kBody, r, g[0].incidence_cos[i], g[0].depth_m[i] / r);
    const double want = m.AxialSigma(a);
    ratio += sd[i] * sd[i] / (want * want);
    bias += mean[i] - r;
  }
  EXPECT_NEAR(std::sqrt(ratio / n), 1.0, 0.1);
  EXPECT_NEAR(bias / n, 0.0, 1e-4);
  // sigma grows as amplitude falls: the corners (vignetting, 1/r^2, obliquity) are noisier
  EXPECT_GT(sd[0], 1.3 * sd[72 * 176 + 88]);
}

TEST(ToFNoise, MixedPixelsOnlyAtTheStepAndBetweenSurfaces) {
  const SensorPreset p = Only(Sr4000(), {"mixed_pixels"});
  const CameraIntrinsics& k = p.intrinsics;
  // a near half-plane at 1.5 m in front of a wall at 2.5 m; its edge projects to column 89.2,
  // between the sub-pixel strata 88.67, 89.0 | 89.33 of pixel 89
  const double z_near = 1.5, z_far = 2.5;
  const double edge_x = (89.2 - k.cx) / k.fx * z_near;
  const auto g = Render(p,
                        {CameraRect(TestPose(), -20, edge_x, -20, 20, z_near),
                         CameraRect(TestPose(), -20, 20, -20, 20, z_far)},
                        3);
  auto frame = Model(p).Apply(g, 3, 0);
  ASSERT_TRUE(frame.ok());
  const double u_edge = 89.2;
  int rows_with_mixed = 0;
  for (int y = 0; y < k.height; ++y) {
    bool mixed_in_row = false;
    for (int x = 0; x < k.width; ++x) {
      const size_t i = static_cast<size_t>(y) * k.width + x;
      ASSERT_TRUE(frame->valid[i]);
      const double z = frame->depth_m[i];
      const bool pure = std::abs(z - z_near) < 1e-4 || std::abs(z - z_far) < 1e-4;
      if (pure) continue;
      mixed_in_row = true;
      EXPECT_LT(std::abs(x - u_edge), 1.5) << x << "," << y << " z " << z;
      EXPECT_GT(z, z_near);
      EXPECT_LT(z, z_far);
    }
    rows_with_mixed += mixed_in_row;
  }
  EXPECT_EQ(rows_with_mixed, k.height);
}

TEST(ToFNoise, DropoutRisesWithIncidenceAngle) {
  SensorPreset p = Only(Sr4000(), {"dropout", "vignetting"});
  ASSERT_TRUE(ApplySensorOverride("noise.dropout_amplitude", "0.1", &p).ok());
  const ToFSensorModel m = Model(p);
  std::vector<double> rates;
  for (double deg : {0.0, 60.0, 70.0, 72.0, 74.0, 85.0}) {
    const auto g = Render(p, {testing::TiltedPlane(TestPose(), 3.0, deg * M_PI / 180)}, 1);
    auto frame = m.Apply(g, 11, 0);
    ASSERT_TRUE(frame.ok());
    // the central columns see the plane at about 3 m whatever its tilt
    size_t hits = 0, dropped = 0;
    double expected = 0;
    for (size_t i = 0; i < frame->pixel_count(); ++i) {
      if (g[0].hit_kind[i] == 0 || std::abs(int(i % 176) - 87.5) > 4) continue;
      ++hits;
      dropped += !frame->valid[i];
      // P(A + N(0, sigma_A) < threshold)
      const double r = g[0].range_m[i];
      const double a =
          m.ReturnAmplitude(HitKind::kOccluder, r, g[0].incidence_cos[i], g[0].depth_m[i] / r);
      expected += 0.5 * std::erfc((a - 0.1) / (p.noise.amplitude_sigma * std::sqrt(2.0)));
    }
    ASSERT_EQ(hits, 8u * 144);
    rates.push_back(double(dropped) / hits);
    EXPECT_NEAR(rates.back(), expected / hits, 0.05) << deg << " degrees";
  }
  EXPECT_LT(rates.front(), 0.01);
  for (size_t j = 1; j < rates.size(); ++j) EXPECT_GE(rates[j], rates[j - 1]) << j;
  EXPECT_GT(rates[3], rates[1] + 0.1);
  EXPECT_GT(rates.back(), 0.99);
}

TEST(ToFNoise, WallBeyondUnambiguousRangeWraps) {
  const SensorPreset p = Only(Sr4000(), {"phase_wrapping", "range_limits"});
  const double r_amb = p.UnambiguousRange();
  ASSERT_NEAR(r_amb, 5.0, 0.005);
  const auto g = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 6.0)}, 1);
  auto frame = Model(p).Apply(g, 1, 0);
  ASSERT_TRUE(frame.ok());
  ASSERT_EQ(frame->valid_count(), frame->pixel_count());
  for (size_t i = 0; i < frame->pixel_count(); ++i)
    EXPECT_NEAR(frame->range_m[i], g[0].range_m[i] - r_amb, 1e-4);
  // the central pixel of a 6 m wall reads 1 m
  EXPECT_NEAR(frame->depth_m[72 * 176 + 88], 1.0, 0.005);

  // without wrapping the reading is beyond max_range_m and dropped
  const SensorPreset q = Only(Sr4000(), {"range_limits"});
  auto unwrapped = Model(q).Apply(g, 1, 0);
  ASSERT_TRUE(unwrapped.ok());
  EXPECT_EQ(unwrapped->valid_count(), 0u);
}

TEST(ToFNoise, WigglingQuantisationAndOutliers) {
  const auto plane = CameraRect(TestPose(), -20, 20, -20, 20, 2.0);
  const SensorPreset base = Sr4000();
  const auto g = Render(base, {plane}, 1);
  const size_t centre = 72 * 176 + 88;

  const ToFSensorModel wiggle = Model(Only(base, {"wiggling"}));
  auto w = wiggle.Apply(g, 1, 0);
  ASSERT_TRUE(w.ok());
  const double r = g[0].range_m[centre];
  EXPECT_NEAR(w->range_m[centre] - r, wiggle.WigglingError(r), 1e-6);
  EXPECT_NEAR(wiggle.WigglingError(r + base.UnambiguousRange() / 4), wiggle.WigglingError(r), 1e-9);
  // its two terms (R_amb / 4 and R_amb / 8) bound it
  const double bound = base.noise.wiggling_amplitude_m + base.noise.wiggling8_amplitude_m;
  EXPECT_GT(base.noise.wiggling8_amplitude_m, 0.0);
  for (size_t i = 0; i < w->pixel_count(); ++i)
    EXPECT_LE(std::abs(w->range_m[i] - g[0].range_m[i]), bound + 1e-6);

  const SensorPreset qp = Only(base, {"quantisation", "axial"});
  auto q = Model(qp).Apply(g, 1, 0);
  ASSERT_TRUE(q.ok());
  for (size_t i = 0; i < q->pixel_count(); ++i) {
    const double steps = q->depth_m[i] / qp.depth_step_m;
    EXPECT_NEAR(steps, std::round(steps), 1e-2);
  }

  SensorPreset op = Only(base, {"outliers"});
  ASSERT_TRUE(ApplySensorOverride("noise.outlier_probability", "0.01", &op).ok());
  auto o = Model(op).Apply(g, 5, 0);
  ASSERT_TRUE(o.ok());
  size_t outliers = 0;
  for (size_t i = 0; i < o->pixel_count(); ++i) {
    if (std::abs(o->range_m[i] - g[0].range_m[i]) > 0.01) ++outliers;
    EXPECT_GE(o->range_m[i], op.min_range_m);
    EXPECT_LE(o->range_m[i], op.max_range_m);
  }
  // binomial(25344, 0.01): 253 +/- 16; nearly all replaced ranges are far from the plane
  EXPECT_GT(outliers, 180u);
  EXPECT_LT(outliers, 320u);
}

TEST(ToFNoise, MotionBlurAveragesSubframes) {
  const SensorPreset p = Only(Sr4000(), {});
  const ToFSensorModel m = Model(p);
  const auto a = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 1);
  const auto b = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.1)}, 1);
  auto frame = m.ApplySubframes({a, b}, 1, 0);
  ASSERT_TRUE(frame.ok());
  for (size_t i = 0; i < frame->pixel_count(); ++i) {
    EXPECT_GT(frame->depth_m[i], 2.04);
    EXPECT_LT(frame->depth_m[i], 2.05);  // the nearer, brighter return weighs more
  }
  const auto t = m.SubframeTimes(4);
  ASSERT_EQ(t.size(), 4u);
  // over the preset's integration time, 8.5 ms (not the 40 ms of a frame at 25 Hz)
  EXPECT_DOUBLE_EQ(t[0], 0.125 * 0.0085);
  EXPECT_DOUBLE_EQ(t[3], 0.875 * 0.0085);
}

// dark surfaces read farther: b ln(A_ref / A) between a white and a dark wall at 2 m
TEST(ToFNoise, DarkSurfaceReadsFartherByTheIntensityBias) {
  SensorPreset white = Only(Sr4000(), {"intensity_bias"});
  ASSERT_TRUE(ApplySensorOverride("noise.reflectivity_occluder", "0.99", &white).ok());
  SensorPreset dark = white;
  ASSERT_TRUE(ApplySensorOverride("noise.reflectivity_occluder", "0.1", &dark).ok());
  const auto g = Render(white, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 1);
  auto w = Model(white).Apply(g, 1, 0);
  auto d = Model(dark).Apply(g, 1, 0);
  ASSERT_TRUE(w.ok() && d.ok());
  const size_t centre = 72 * 176 + 88;
  // A = 1 for the white wall at the reference range: no error; the dark one reads farther
  EXPECT_NEAR(w->range_m[centre], g[0].range_m[centre], 1e-5);
  EXPECT_NEAR(d->range_m[centre] - w->range_m[centre], 0.004 * std::log(0.99 / 0.1), 1e-4);
  EXPECT_GT(d->range_m[centre] - w->range_m[centre], 0.009);  // 9.2 mm
}

// one camera's pattern: the same offsets in every frame and every run, another camera's differ
TEST(ToFNoise, FixedPatternIsTheCamerasNotTheRunsOrTheFrames) {
  const SensorPreset p = Only(Sr4000(), {"fixed_pattern"});
  const auto g = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 1);
  auto a = Model(p).Apply(g, 1, 0);
  auto b = Model(p).Apply(g, 99, 7);
  SensorPreset other = p;
  ASSERT_TRUE(ApplySensorOverride("noise.fixed_pattern_seed", "4001", &other).ok());
  auto c = Model(other).Apply(g, 1, 0);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a->range_m, b->range_m);
  EXPECT_NE(a->range_m, c->range_m);
  double s2 = 0;
  for (size_t i = 0; i < g[0].pixel_count(); ++i) {
    const double o = a->range_m[i] - g[0].range_m[i];
    s2 += o * o;
  }
  EXPECT_NEAR(std::sqrt(s2 / g[0].pixel_count()), 0.001, 0.00005);  // the preset's 1 mm
}

// a concave corner: two walls meeting at 90 degrees along a vertical edge 2.5 m in front of the
// camera. Each wall lights the other, and the longer path of that light makes the walls read
// farther (real ToF cameras overestimate range in a corner). Beside the edge the walls light each
// other most, but over short paths; a metre out the bounce light is weaker against a weaker
// direct return (the illumination's fall-off) and travels farther: there the error is larger.
TEST(ToFNoise, ConcaveCornerReadsFarther) {
  const double edge_z = 2.5;
  // the walls: x = +-(edge_z - z) for z in [edge_z - 3, edge_z], 6 m tall
  const Eigen::Vector3d a(-3, -3, edge_z - 3), b(0, -3, edge_z), c(-3, 3, edge_z - 3),
      d(0, 3, edge_z), e(3, -3, edge_z - 3), f(3, 3, edge_z - 3);
  const TriangleMesh left = testing::MeshInCamera(TestPose(), {a, b, c, d}, {{0, 2, 1}, {1, 2, 3}});
  const TriangleMesh right =
      testing::MeshInCamera(TestPose(), {b, e, d, f}, {{0, 2, 1}, {1, 2, 3}});
  SensorPreset p = Only(Sr4000(), {"multipath"});
  const auto g = Render(p, {left, right}, 1);
  const ToFSensorModel with = Model(p);
  p.noise.multipath = false;
  const ToFSensorModel without = Model(p);
  auto m = with.Apply(g, 1, 0);
  auto plain = without.Apply(g, 1, 0);
  ASSERT_TRUE(m.ok() && plain.ok());
  const int row = 72;
  auto error_at = [&](int x) {
    const size_t i = static_cast<size_t>(row) * 176 + x;
    EXPECT_NEAR(plain->range_m[i], g[0].range_m[i], 1e-5);
    return m->range_m[i] - g[0].range_m[i];
  };
  // the edge projects onto column 87.5; the image's sides look at the walls 1.5 m nearer
  const double near_edge = error_at(84), side = error_at(10), other_side = error_at(165);
  std::printf("multipath range error: %.1f mm beside the edge, %.1f / %.1f mm at the sides\n",
              near_edge * 1e3, side * 1e3, other_side * 1e3);
  // farther everywhere along the row, by millimetres to centimetres, symmetric about the edge
  for (int x = 2; x < 174; x += 4) {
    EXPECT_GT(error_at(x), 0.005) << x;
    EXPECT_LT(error_at(x), 0.06) << x;
  }
  EXPECT_GT(near_edge, 0.01);
  EXPECT_GT(side, near_edge);
  EXPECT_NEAR(side, other_side, 0.05 * side);
  // a flat wall sees nothing of itself: no multipath error
  const auto flat = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 2.0)}, 1);
  auto wall = with.Apply(flat, 1, 0);
  ASSERT_TRUE(wall.ok());
  EXPECT_NEAR(wall->range_m[72 * 176 + 88], flat[0].range_m[72 * 176 + 88], 1e-5);
}

TEST(ToFNoise, SeedsAndThreadsDecideTheBytes) {
  const SensorPreset p = Sr4000();  // every effect on
  const ToFSensorModel m = Model(p);
  const TriangleMesh body = testing::IcoSphere(TestPose(), {0, 0, 2.0}, 0.4, 3);
  const auto g = Render(p, {CameraRect(TestPose(), -20, 20, -20, 20, 3.0)}, 3, &body);
  auto a = m.Apply(g, 42, 3, 1);
  auto b = m.Apply(g, 42, 3, 2);
  auto c = m.Apply(g, 43, 3, 2);
  auto d = m.Apply(g, 42, 4, 2);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok() && d.ok());
  EXPECT_EQ(a->depth_m, b->depth_m);
  EXPECT_EQ(a->range_m, b->range_m);
  EXPECT_EQ(a->amplitude, b->amplitude);
  EXPECT_EQ(a->valid, b->valid);
  EXPECT_EQ(a->body_part, b->body_part);
  EXPECT_NE(a->depth_m, c->depth_m);
  EXPECT_NE(a->depth_m, d->depth_m);
  auto again = m.Apply(g, 42, 3, 2);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(a->depth_m, again->depth_m);
  DepthFrame reused = *c;  // buffers full of another frame's values
  ASSERT_TRUE(m.ApplyInto(g, 42, 3, &reused, 2).ok());
  EXPECT_EQ(a->depth_m, reused.depth_m);
  EXPECT_EQ(a->valid, reused.valid);
  EXPECT_EQ(a->amplitude, reused.amplitude);
}

TEST(ToFNoise, MismatchedGeometryIsAStatus) {
  const SensorPreset p = Sr4000();
  GeometryFrame small;
  small.width = 10;
  small.height = 10;
  auto frame = Model(p).Apply({small}, 1, 0);
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.status().message().find("176x144"), std::string::npos)
      << frame.status().message();
  EXPECT_FALSE(Model(p).Apply({}, 1, 0).ok());
  SensorPreset bad = p;
  bad.min_range_m = 9;
  EXPECT_FALSE(ToFSensorModel::Create(bad).ok());
}

}  // namespace
}  // namespace posecast
