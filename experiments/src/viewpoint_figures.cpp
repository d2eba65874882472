#include "viewpoint_figures.h"

#include <cmath>

#include "plot_png.h"

namespace posecast {

Status WriteViewpointFigures(const ViewpointFigureData& d, const std::string& out_dir,
                             std::vector<std::string>* files) {
  auto write = [&](const std::string& name, const StatusOr<RgbImage>& image) -> Status {
    POSECAST_RETURN_IF_ERROR(image.status().WithContext(name));
    const std::string path = out_dir + "/" + name;
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, *image));
    files->push_back(path);
    return Status::Ok();
  };
  // error against azimuth, one curve per action
  std::vector<plot::Series> curves;
  for (size_t a = 0; a < d.actions.size(); ++a)
    curves.push_back({d.actions[a], d.azimuth_error[a], plot::SeriesColour(static_cast<int>(a))});
  if (!curves.empty())
    POSECAST_RETURN_IF_ERROR(write("viewpoint_azimuth.png",
                                   plot::PolarChart("ERROR AGAINST THE SENSOR AZIMUTH (0 = FRONT)",
                                                    d.azimuth_deg, curves, "MEAN ERROR (M)")));
  for (size_t q = 0; q < d.sequences.size(); ++q) {
    const std::vector<std::vector<LoopFrame>>& loops = d.frames[q];
    if (loops.empty() || loops[0].empty()) continue;
    // the sensor's path in the person's frame: the person faces up, their left is on the left
    std::vector<plot::PathSeries> paths;
    for (size_t p = 0; p < d.policies.size(); ++p) {
      plot::PathSeries s;
      s.name = PolicyName(d.policies[p]);
      s.colour = plot::SeriesColour(static_cast<int>(p));
      for (const LoopFrame& f : loops[p]) {
        const double a = f.relative.azimuth_deg * M_PI / 180;
        s.x.push_back(-f.relative.distance_m * std::sin(a));
        s.y.push_back(f.relative.distance_m * std::cos(a));
      }
      paths.push_back(std::move(s));
    }
    POSECAST_RETURN_IF_ERROR(
        write("viewpoint_paths_" + d.sequences[q] + ".png",
              plot::PathChart("SENSOR PATHS AROUND THE PERSON (FACING UP): " + d.sequences[q],
                              paths, {{0, 0, 0.25, "PERSON", {0, 0, 0}}})));
    // error over time (a line needs two frames)
    if (loops[0].size() < 2) continue;
    std::vector<double> t;
    for (const LoopFrame& f : loops[0]) t.push_back(f.time_s);
    std::vector<plot::Series> lines;
    for (size_t p = 0; p < d.policies.size(); ++p) {
      plot::Series s{PolicyName(d.policies[p]), {}, plot::SeriesColour(static_cast<int>(p))};
      for (const LoopFrame& f : loops[p]) s.y.push_back(f.error_m);
      s.y.resize(t.size(), std::nan(""));
      lines.push_back(std::move(s));
    }
    POSECAST_RETURN_IF_ERROR(write("viewpoint_error_time_" + d.sequences[q] + ".png",
                                   plot::LineChart("ERROR OVER TIME: " + d.sequences[q], "TIME (S)",
                                                   "ERROR (M)", t, lines, false)));
  }
  return Status::Ok();
}

}  // namespace posecast
