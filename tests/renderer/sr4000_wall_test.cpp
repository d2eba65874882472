// The wall experiment of Chiabrando et al. (2009) on the SR4000 preset, every effect on: a flat
// white wall faced at 1.30 m, 100 frames, the per-pixel standard deviation of the range at the
// image centre. The real camera gave 4.0 mm at 8.5 ms integration time and 3.7 mm at 9.75 ms.
#include "posecast/renderer/wall_noise.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace posecast {
namespace {

// the white wall: the preset's reference reflectivity
constexpr double kWhite = 0.99;

WallNoise Wall(double integration_time_s, double distance_m = 1.30) {
  auto p = LoadSensorPreset("sr4000");
  EXPECT_TRUE(p.ok()) << p.status().ToString();
  EXPECT_TRUE(
      ApplySensorOverride("integration_time_s", std::to_string(integration_time_s), &*p).ok());
  auto wall = MeasureWallNoise(*p, distance_m, kWhite, 100, 2009);
  EXPECT_TRUE(wall.ok()) << wall.status().ToString();
  return wall.ok() ? *wall : WallNoise{};
}

TEST(Sr4000Wall, CentreSigmaMatchesTheMeasurementAt8_5ms) {
  const WallNoise s = Wall(0.0085);
  EXPECT_NEAR(s.centre_sd_m, 0.0040, 0.0004) << s.centre_sd_m;
  // the simulation agrees with the model's closed form
  EXPECT_NEAR(s.centre_sd_m / s.model_centre_sd_m, 1.0, 0.06);
  // Gaussian: kurtosis 3, and 68.3 / 95.4 / 99.7 % within 1 / 2 / 3 sigma (2,500 residuals)
  EXPECT_NEAR(s.kurtosis, 3.0, 0.3);
  EXPECT_NEAR(s.within_sd[0], 0.683, 0.03);
  EXPECT_NEAR(s.within_sd[1], 0.954, 0.015);
  EXPECT_NEAR(s.within_sd[2], 0.997, 0.004);
  // the border is noisier: vignetting, the illumination's fall-off, the longer and oblique rays
  // (the preset's fall-off is chosen for 1.5 at the middle of the left and right edges)
  EXPECT_NEAR(s.border_sd_m / s.centre_sd_m, 1.5, 0.1);
  EXPECT_EQ(s.centre_valid, 1.0);
  std::printf(
      "8.5 ms: centre %.2f mm (model %.2f), border / centre %.2f, kurtosis %.2f, within "
      "1/2/3 sd %.3f / %.3f / %.3f, outliers %d\n",
      s.centre_sd_m * 1e3, s.model_centre_sd_m * 1e3, s.border_sd_m / s.centre_sd_m, s.kurtosis,
      s.within_sd[0], s.within_sd[1], s.within_sd[2], s.outliers);
}

TEST(Sr4000Wall, LongerIntegrationLowersTheNoiseAsMeasuredAt9_75ms) {
  const WallNoise s = Wall(0.00975);
  EXPECT_NEAR(s.centre_sd_m, 0.0037, 0.00037) << s.centre_sd_m;
  // the same seed at 8.5 ms: shot noise falls as 1 / sqrt(t), 4.0 -> 3.73 mm
  const WallNoise base = Wall(0.0085);
  EXPECT_NEAR(s.centre_sd_m / base.centre_sd_m, std::sqrt(8.5 / 9.75), 0.03);
  std::printf("9.75 ms: centre %.2f mm (8.5 ms: %.2f mm)\n", s.centre_sd_m * 1e3,
              base.centre_sd_m * 1e3);
}

// noise grows with distance, and a white wall close to the camera saturates
TEST(Sr4000Wall, NoiseGrowsWithDistanceAndAWhiteWallSaturatesUpClose) {
  const WallNoise near_wall = Wall(0.0085, 0.5), far_wall = Wall(0.0085, 3.0);
  EXPECT_EQ(near_wall.centre_valid, 0.0);  // saturated
  EXPECT_EQ(far_wall.centre_valid, 1.0);
  EXPECT_GT(far_wall.centre_sd_m, 2.3 * Wall(0.0085).centre_sd_m);  // at least linear in range
}

}  // namespace
}  // namespace posecast
