#include "posecast/experiments/occlusion_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "plot_png.h"
#include "posecast/core/joints.h"

namespace posecast {
namespace {

using json = nlohmann::json;

// the parts' labels under the bars: the font is 6 pixels a character at scale 1, a bar group
// about 60
constexpr const char* kPartLabels[kBodyPartCount] = {
    "",       "TORSO", "HEAD",   "L SHLD", "L UARM", "L LARM", "R SHLD", "R UARM",
    "R LARM", "L HIP", "L ULEG", "L LLEG", "R HIP",  "R ULEG", "R LLEG"};

// the shares of `counts` in their total, NaN for an empty bin; `key` names them in messages
StatusOr<std::vector<double>> Shares(const std::string& file, const json& counts,
                                     const std::string& key) {
  if (!counts.is_array() || counts.size() != 20)
    return InvalidArgumentError(file + ": '" + key + "' must be a list of 20 frame counts");
  std::vector<double> out;
  double total = 0;
  for (const json& c : counts) {
    if (!c.is_number() || !(c.get<double>() >= 0))
      return InvalidArgumentError(file + ": '" + key + "' must hold counts >= 0");
    out.push_back(c.get<double>());
    total += out.back();
  }
  // an empty bin gets no bar (BarChart draws a 0 as a line on the axis)
  for (double& v : out) v = v > 0 ? v / total : std::nan("");
  return out;
}

// a number or null of a part's entry; null reads as NaN (no bar)
StatusOr<double> PartValue(const std::string& file, const json& parts, const std::string& part,
                           const char* key) {
  if (!parts.contains(part) || !parts.at(part).is_object() || !parts.at(part).contains(key))
    return InvalidArgumentError(file + ": 'parts." + part + "." + key + "' missing");
  const json& v = parts.at(part).at(key);
  if (v.is_null()) return std::nan("");
  if (!v.is_number())
    return InvalidArgumentError(file + ": 'parts." + part + "." + key + "' must be a number");
  return v.get<double>();
}

// two panels one above the other on white
RgbImage Stack(const RgbImage& a, const RgbImage& b) {
  RgbImage out(std::max(a.width, b.width), a.height + b.height, 255, 255, 255);
  for (const auto& [image, y0] : {std::make_pair(&a, 0), std::make_pair(&b, a.height)})
    for (int y = 0; y < image->height; ++y)
      std::memcpy(out.rgb.data() + 3 * static_cast<size_t>(y0 + y) * out.width,
                  image->rgb.data() + 3 * static_cast<size_t>(y) * image->width,
                  3 * static_cast<size_t>(image->width));
  return out;
}

}  // namespace

Status WriteOcclusionHistogram(const std::string& summary_json_path, const std::string& png_path) {
  const std::string& file = summary_json_path;
  std::ifstream in(file);
  if (!in) return NotFoundError(file + ": cannot open the occlusion summary");
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "posecast-occlusion-summary")
    return InvalidArgumentError(file +
                                ": not an occlusion summary ('format' must be "
                                "\"posecast-occlusion-summary\")");
  if (!j.contains("occluded_fraction") || !j.at("occluded_fraction").is_object() ||
      !j.at("occluded_fraction").contains("counts"))
    return InvalidArgumentError(file + ": 'occluded_fraction.counts' missing");

  // the histogram: measured, and the targets beside them when there are any
  std::vector<std::string> bins;
  for (int b = 0; b < 20; ++b) {
    char label[16];
    std::snprintf(label, sizeof label, "%.2g", b * 0.05);
    bins.push_back(label);
  }
  std::vector<plot::Series> histogram;
  POSECAST_ASSIGN_OR_RETURN(
      std::vector<double> measured,
      Shares(file, j.at("occluded_fraction").at("counts"), "occluded_fraction.counts"));
  histogram.push_back({"MEASURED", measured, plot::SeriesColour(0)});
  const bool targets = j.contains("target") && j.at("target").is_object();
  if (targets) {
    if (!j.at("target").contains("counts"))
      return InvalidArgumentError(file + ": 'target.counts' missing");
    POSECAST_ASSIGN_OR_RETURN(std::vector<double> target,
                              Shares(file, j.at("target").at("counts"), "target.counts"));
    histogram.push_back({"TARGET", target, plot::SeriesColour(1)});
  }
  const std::string frames = std::to_string(j.value("frames", 0));
  POSECAST_ASSIGN_OR_RETURN(RgbImage top,
                            plot::BarChart("OCCLUDED FRACTION, " + frames + " FRAMES, BINS OF 0.05",
                                           "SHARE OF FRAMES", bins, histogram));

  // per body part: the mean hidden share, and how often more than half of it is hidden
  if (!j.contains("parts") || !j.at("parts").is_object())
    return InvalidArgumentError(file + ": 'parts' missing");
  std::vector<std::string> parts;
  plot::Series mean{"MEAN HIDDEN", {}, plot::SeriesColour(0)};
  plot::Series half{"FRAMES MORE THAN HALF HIDDEN", {}, plot::SeriesColour(2)};
  for (int p = 1; p < kBodyPartCount; ++p) {
    const std::string name(kBodyPartNames[p]);
    parts.push_back(kPartLabels[p]);
    POSECAST_ASSIGN_OR_RETURN(double m, PartValue(file, j.at("parts"), name, "mean_occluded"));
    POSECAST_ASSIGN_OR_RETURN(double h,
                              PartValue(file, j.at("parts"), name, "more_than_half_hidden"));
    mean.y.push_back(m);
    half.y.push_back(h);
  }
  POSECAST_ASSIGN_OR_RETURN(
      RgbImage bottom, plot::BarChart("HIDDEN SHARE PER BODY PART", "SHARE", parts, {mean, half}));
  return WritePngRgb8(png_path, Stack(top, bottom));
}

}  // namespace posecast
