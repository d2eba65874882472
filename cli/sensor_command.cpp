// `posecast sensor [PRESET]`: a sensor preset as the ToF model reads it, and the noise it gives on
// a flat wall against distance, in closed form and simulated frame by frame (the calibration a
// user repeats with a real camera, e.g. Chiabrando et al. 2009 for the SR4000).
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cli_commands.h"
#include "posecast/renderer/sensor_preset.h"
#include "posecast/renderer/tof_noise.h"
#include "posecast/renderer/wall_noise.h"

namespace posecast::cli {
namespace {

struct SensorArgs {
  std::string preset = "sr4000";
  std::vector<std::string> overrides;
  std::string distances = "0.5,0.8,1.0,1.3,1.5,2.0,2.5,3.0,3.5,4.0,4.5";
  double reflectivity = 0.99;
  int frames = 100;
  uint64_t seed = 1;
};

StatusOr<std::vector<double>> ParseDistances(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !(d > 0 && d <= 100))
      return InvalidArgumentError("--distances: '" + item +
                                  "' is not a distance in (0, 100] m; expected e.g. 0.8,1.3,2");
    out.push_back(d);
  }
  if (out.empty()) return InvalidArgumentError("--distances: expected at least one distance");
  return out;
}

Status ShowSensor(const SensorArgs& args) {
  POSECAST_ASSIGN_OR_RETURN(SensorPreset p, LoadSensorPreset(args.preset));
  POSECAST_RETURN_IF_ERROR(ApplySensorOverrides(args.overrides, &p));
  POSECAST_ASSIGN_OR_RETURN(std::vector<double> distances, ParseDistances(args.distances));
  POSECAST_ASSIGN_OR_RETURN(ToFSensorModel model, ToFSensorModel::Create(p));
  const ToFNoiseParameters& n = p.noise;
  const bool shot = n.axial_model == ToFNoiseParameters::AxialModel::kShot;
  std::printf("sensor:       %s\n", p.name.c_str());
  std::printf("image:        %d x %d pixels, fx %.2f fy %.2f, %.3g Hz\n", p.intrinsics.width,
              p.intrinsics.height, p.intrinsics.fx, p.intrinsics.fy, p.frame_rate_hz);
  std::printf("integration:  %.4g ms", p.IntegrationTime() * 1e3);
  if (p.integration_time_min_s > 0 || p.integration_time_max_s > 0)
    std::printf(" (the sensor allows %.4g to %.4g ms)", p.integration_time_min_s * 1e3,
                p.integration_time_max_s * 1e3);
  std::printf("\nrange:        %.3g to %.3g m, wraps at %.4g m\n", p.min_range_m, p.max_range_m,
              p.UnambiguousRange());
  if (shot) {
    std::printf("axial noise:  shot noise (Lange), anchored at %.2f mm at %.2f m and %.4g ms\n",
                n.anchor_sigma_m * 1e3, n.anchor_range_m, n.anchor_integration_time_s * 1e3);
    std::printf("              gain %.4g electrons/s per unit amplitude, full well %.4g\n",
                model.GainElectronsPerSecond(), n.full_well_electrons);
  } else {
    std::printf("axial noise:  %.2f mm / relative amplitude\n", n.sigma_ref_m * 1e3);
  }
  std::printf("\nwall of reflectivity %.2f facing the camera", args.reflectivity);
  if (args.frames > 0)
    std::printf(", %d frames simulated (seed %llu)", args.frames,
                static_cast<unsigned long long>(args.seed));
  std::printf(":\n%10s %12s %14s %14s %8s\n", "distance_m", "model_sd_mm", "centre_sd_mm",
              "border/centre", "valid");
  // the model with the wall's reflectivity, for the closed form without simulated frames
  SensorPreset wall = p;
  wall.noise.reflectivity_occluder = args.reflectivity;
  POSECAST_ASSIGN_OR_RETURN(ToFSensorModel m, ToFSensorModel::Create(wall));
  for (double d : distances) {
    if (args.frames > 0) {
      POSECAST_ASSIGN_OR_RETURN(WallNoise w,
                                MeasureWallNoise(p, d, args.reflectivity, args.frames, args.seed));
      std::printf("%10.2f %12.2f %14.2f %14.2f %7.0f%%\n", d, w.model_centre_sd_m * 1e3,
                  w.centre_sd_m * 1e3, w.centre_sd_m > 0 ? w.border_sd_m / w.centre_sd_m : 0.0,
                  w.centre_valid * 100);
    } else {
      const double a = m.ReturnAmplitude(HitKind::kOccluder, d, 1.0, 1.0);
      const bool saturated =
          n.saturation && n.full_well_electrons > 0 && m.OffsetElectrons(a) > n.full_well_electrons;
      std::printf("%10.2f %12.2f %14s %14s %8s\n", d, m.AxialSigma(a) * 1e3, "-", "-",
                  saturated ? "saturated" : "-");
    }
  }
  return Status::Ok();
}

}  // namespace

void AddSensorCommands(CLI::App& app, CommandRegistry& registry) {
  static SensorArgs args;
  CLI::App* sensor = app.add_subcommand(
      "sensor",
      "print a sensor preset and the range noise it gives on a flat wall against distance");
  sensor->add_option("preset", args.preset, "a preset name or a preset YAML file")
      ->capture_default_str();
  sensor->add_option("--set", args.overrides, "a preset key=value, e.g. integration_time_s=0.012")
      ->type_name("KEY=VALUE");
  sensor->add_option("--distances", args.distances, "wall distances in metres, comma-separated")
      ->capture_default_str();
  sensor->add_option("--reflectivity", args.reflectivity, "the wall's reflectivity")
      ->check(CLI::Range(0.001, 1.0))
      ->capture_default_str();
  sensor->add_option("--frames", args.frames, "frames simulated per distance; 0: the model only")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  sensor->add_option("--seed", args.seed, "seed of the simulated frames")->capture_default_str();
  registry.Bind(sensor, [] { return ShowSensor(args); });
}

}  // namespace posecast::cli
