// `posecast generate`: a scenario's sequences written as datasets people can use at once.
//
// DIR/<sequence>/ holds depth/NNNNNN.png (16-bit millimetres, 0 = invalid), labels/NNNNNN.png,
// joints.csv, camera.json, meta.json, optional cloud/NNNNNN.pcd and previews/NNNNNN.png (see
// dataset_writer.h); DIR/itop/<name>_depth_map.h5 and <name>_labels.h5 hold every frame of the
// run in the ITOP dataset's layout (itop_writer.h), one pair per sensor resolution. With the
// occlusion outputs on (OcclusionOutputsOn), each sequence also gets occlusion/ and
// amodal_labels/, and DIR/occlusion_summary.json summarises every frame of the run's sequences,
// resumed ones included (occlusion_summary.h). Every file is
// written under a temporary name and renamed when complete. A run that is interrupted resumes
// where it stopped: sequences keep their finished frames; the ITOP pair, which is only renamed
// into place at the end, is rebuilt from re-rendered frames (rendering is deterministic, so the
// bytes are the same).
//
// By default the caller's thread renders while one writer thread writes (GenerateOptions::
// writer_threads): frames pass through a few recycled slots, the writer takes them in order,
// and the files are those of the serial mode byte for byte. An error on either side stops the
// run and is returned with the file it concerns; what was written stays resumable. What is
// fsynced when: dataset_writer.h (sequences), itop_writer.h (the pair, at Close()).
//
// With GenerateOptions::shard, a run writes one shard's frames as a part folder that
// MergeShards() joins with the other shards' into the single run's folder (shards.h).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/datasets/occlusion_summary.h"
#include "posecast/datasets/png_encoder.h"
#include "posecast/datasets/shards.h"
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
  /// The same frame rendered into `out`, whose buffers a source may reuse (generate renders
  /// into a few frames it recycles). By default `*out = Render(sequence, frame)`.
  virtual Status RenderInto(int sequence, int frame, SimulatedFrame* out);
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
  /// bar with it. With a writer thread it is called on that thread, one call at a time.
  std::function<void(int64_t, int64_t)> progress;
  /// Threads that write while the caller renders: 1 = one writer thread, so frame n + 1 is
  /// rendered while frame n is written; 0 = serial (each frame written before the next is
  /// rendered). Both write the same files with the same bytes in the same order.
  int writer_threads = 1;
  /// Frames in flight with a writer thread (being rendered, queued, being written), >= 1.
  int queue_frames = 3;
  /// zlib level and filters of the depth and label PNGs.
  PngEncodeOptions png;
  /// Sync each sequence when it is finished and the ITOP pair when it is closed
  /// (dataset_writer.h says what is synced when).
  bool fsync = true;
  /// Write only this shard's frames into out_dir, as a part folder for MergeShards()
  /// (shards.h): its ranges of the run's sequences, its ITOP rows, and shard.json when done.
  std::optional<Shard> shard;
};

/// Where a run's time went, seconds. Rendering and waiting are the caller's thread; the rest is
/// the writer's (the caller's too when serial).
struct GenerateTimes {
  double total_s = 0;    ///< Generate() from start to end
  double render_s = 0;   ///< FrameSource::RenderInto
  double wait_s = 0;     ///< rendering held up by the writer (queue full, final drain)
  double write_s = 0;    ///< sequence folders' frame files (PNG, PCD, records)
  double itop_s = 0;     ///< appending to the ITOP pair
  double preview_s = 0;  ///< preview montages
  /// finishing sequences (with a writer thread: waiting for the previous sequence's finish,
  /// which runs beside the writing) and closing the ITOP pair, with fsync
  double finish_s = 0;
};

/// What a run did.
struct GenerateReport {
  int sequences = 0;
  /// The (sequence, frames) ranges the run wrote: one per sequence, or the shard's.
  std::vector<ShardRange> ranges;
  int64_t frames_written = 0;  ///< new frames
  int64_t frames_resumed = 0;  ///< frames found complete on disk
  int64_t previews = 0;
  double mean_occluded_fraction = 0;
  /// DIR/occlusion_summary.json when the occlusion outputs are on, else empty.
  std::string occlusion_summary;
  GenerateTimes times;
};

/// The name of the run's occlusion summary in DIR.
inline constexpr const char* kOcclusionSummaryFile = "occlusion_summary.json";

/// Whether a run writes the occlusion outputs (masks, amodal labels, the summary): the
/// scenario's outputs.occlusion_png, which by default is on when the scenario has occluders,
/// random_occluders or an occlusion block.
bool OcclusionOutputsOn(const Scenario& scenario);

/// Generates every sequence of `source` into options.out_dir.
StatusOr<GenerateReport> Generate(FrameSource& source, const GenerateOptions& options);
/// The same with the frames of `simulation`.
StatusOr<GenerateReport> Generate(Simulation& simulation, const GenerateOptions& options);

/// The preview montage of a frame: coloured depth, body parts, and the point cloud with the
/// ground-truth skeleton seen by an observer beside the sensor.
StatusOr<RgbImage> FramePreview(const SimulatedFrame& frame);

}  // namespace posecast
