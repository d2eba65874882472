// The occlusion figure `posecast generate` draws from occlusion_summary.json: two panels, the
// histogram's bars where the frames are (the targets' beside them only when there are targets),
// and errors that name the file and the key.
#include "posecast/experiments/occlusion_figures.h"

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "plot_png.h"
#include "posecast/datasets/occlusion_summary.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

namespace fs = std::filesystem;

// pixels of `colour` in columns [x0, x1) of rows [y0, y1)
int Count(const RgbImage& im, int x0, int x1, int y0, int y1, std::array<uint8_t, 3> colour) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const uint8_t* p = im.at(x, y);
      n += p[0] == colour[0] && p[1] == colour[1] && p[2] == colour[2];
    }
  return n;
}

class OcclusionFigure : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("posecast_occl_fig_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

// frames measured at 0.31 (bin 6), with or without a target of 0.3
std::string Summary(bool targets) {
  OcclusionSummary s;
  for (int f = 0; f < 4; ++f) {
    FrameOcclusion o;
    o.occluded_fraction = 0.31;
    if (targets) o.occlusion_target = 0.3;
    o.has_ground_truth = true;
    o.part_occluded[1] = 0.8f;  // the torso, more than half hidden
    s.Add(o);
  }
  return s.ToJson();
}

TEST_F(OcclusionFigure, TwoPanelsWithTheBarsWhereTheFramesAre) {
  for (bool targets : {false, true}) {
    const std::string png = (dir_ / "h.png").string();
    ASSERT_TRUE(WriteOcclusionHistogram(Write("s.json", Summary(targets)), png).ok());
    auto im = ReadPngRgb8(png);
    ASSERT_TRUE(im.ok()) << im.status().ToString();
    ASSERT_EQ(im->width, 960);
    ASSERT_EQ(im->height, 2 * 520);  // the histogram above the parts
    // the chart's plot spans columns 90..930 in 20 groups of 42 pixels; bin 6's bars stand in
    // columns 342..384, bin 10's would in 510..552; the bars reach down to row 439
    const auto measured = plot::SeriesColour(0), target = plot::SeriesColour(1);
    EXPECT_GT(Count(*im, 346, 362, 100, 440, measured), 1000) << targets;
    EXPECT_EQ(Count(*im, 514, 548, 100, 440, measured), 0) << targets;
    EXPECT_EQ(Count(*im, 346, 384, 100, 440, target) > 1000, targets);
    // the lower panel: the torso's bars (group 0, columns 90..150) and not the head's
    EXPECT_GT(Count(*im, 94, 120, 520 + 100, 520 + 440, measured), 500);
    EXPECT_EQ(Count(*im, 154, 180, 520 + 100, 520 + 440, measured), 0);
  }
}

TEST_F(OcclusionFigure, ErrorsNameTheFileAndTheKey) {
  const std::string png = (dir_ / "h.png").string();
  Status missing = WriteOcclusionHistogram((dir_ / "none.json").string(), png);
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_NE(missing.message().find("none.json"), std::string::npos);
  Status other = WriteOcclusionHistogram(Write("o.json", R"({"format": "posecast-camera"})"), png);
  EXPECT_NE(other.message().find("not an occlusion summary"), std::string::npos) << other.message();
  std::string text = Summary(true);
  text.replace(text.find("\"parts\""), 7, "\"prats\"");
  Status no_parts = WriteOcclusionHistogram(Write("p.json", text), png);
  EXPECT_NE(no_parts.message().find("'parts' missing"), std::string::npos) << no_parts.message();
  text = Summary(false);
  const size_t counts = text.find("\"counts\"");
  text.replace(counts, 8, "\"cuonts\"");
  Status no_counts = WriteOcclusionHistogram(Write("c.json", text), png);
  EXPECT_NE(no_counts.message().find("'occluded_fraction.counts' missing"), std::string::npos)
      << no_counts.message();
  EXPECT_FALSE(fs::exists(png));
}

}  // namespace
}  // namespace posecast
