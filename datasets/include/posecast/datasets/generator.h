// `posecast generate`: a scenario's sequences written as datasets people can use at once.
//
// DIR/<sequence>/ holds depth/NNNNNN.png (16-bit millimetres, 0 = invalid), labels/NNNNNN.png,
// joints.csv, camera.json, meta.json, optional cloud/NNNNNN.pcd and previews/NNNNNN.png (see
// dataset_writer.h); DIR/itop/<name>_depth_map.h5 and <name>_labels.h5 hold every frame of the
// run in the ITOP dataset's layout (itop_writer.h), one pair per sensor resolution. Every file is
// written under a temporary name and renamed when complete. A run that is interrupted resumes
// where it stopped: sequences keep their finished frames; the ITOP pair, which is only renamed
// into place at the end, is rebuilt from re-rendered frames (rendering is deterministic, so the
// bytes are the same).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/renderer/png_io.h"
#include "posecast/scenarios/simulation.h"

namespace posecast {

/// Where generation gets its sequences and frames: a Simulation (SimulationFrameSource), or a
/// host's plug-in instance that renders the same frames through the ABI.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The scenario the frames come from (its name, text hash, outputs and noise settings).
  virtual const Scenario& scenario() const = 0;
  /// The seed of the run.
  virtual uint64_t seed() const = 0;
  /// The sequences, in the order Render() numbers them.
  virtual const std::vector<SequenceSpec>& sequences() const = 0;
  /// The sensor preset of a sequence, with the scenario's overrides and noise switches.
  virtual const SensorPreset& preset(int sequence) const = 0;
  /// Frame `frame` of sequence `sequence`.
  virtual StatusOr<SimulatedFrame> Render(int sequence, int frame) = 0;
};

/// The frames of a Simulation, rendered directly.
class SimulationFrameSource final : public FrameSource {
 public:
  explicit SimulationFrameSource(Simulation& simulation) : simulation_(simulation) {}
  const Scenario& scenario() const override { return simulation_.scenario(); }
  uint64_t seed() const override { return simulation_.seed(); }
  const std::vector<SequenceSpec>& sequences() const override { return simulation_.sequences(); }
  const SensorPreset& preset(int sequence) const override { return simulation_.preset(sequence); }
  StatusOr<SimulatedFrame> Render(int sequence, int frame) override {
    return simulation_.RenderFrame(sequence, frame);
  }

 private:
  Simulation& simulation_;
};

/// Options of a run.
struct GenerateOptions {
  std::string out_dir;
  std::optional<int> frames;  ///< cap on frames per sequence (on top of the scenario's)
  bool force = false;         ///< overwrite sequences of another scenario
  /// Write a preview montage (depth, body parts, 3D view) every preview_every frames; 0 = the
  /// scenario's outputs.previews decides (25 when on).
  int preview_every = 0;
  /// Called after every frame with (frames done, frames in the run); the CLI draws a progress
  /// bar with it.
  std::function<void(int64_t, int64_t)> progress;
};

/// What a run did.
struct GenerateReport {
  int sequences = 0;
  int64_t frames_written = 0;  ///< new frames
  int64_t frames_resumed = 0;  ///< frames found complete on disk
  int64_t previews = 0;
  double mean_occluded_fraction = 0;
};

/// Generates every sequence of `source` into options.out_dir.
StatusOr<GenerateReport> Generate(FrameSource& source, const GenerateOptions& options);
/// The same with the frames of `simulation`.
StatusOr<GenerateReport> Generate(Simulation& simulation, const GenerateOptions& options);

/// The preview montage of a frame: coloured depth, body parts, and the point cloud with the
/// ground-truth skeleton seen by an observer beside the sensor.
StatusOr<RgbImage> FramePreview(const SimulatedFrame& frame);

}  // namespace posecast
