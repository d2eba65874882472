// Small PNG charts for the experiment's figures: grouped bar charts (Figs. 2.11, 2.13), line
// charts (Fig. 2.12, zeta_2 curves), confusion matrices, and two top views for a sensor moving
// around a person: polar charts (a value against the sensor's azimuth) and path charts (sensor
// paths in the person-centred frame). All are drawn on an RgbImage with a built-in 5 x 7 bitmap
// font (digits, letters shown upper-case, and . - : = ( ) / _ , + % < >).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "posecast/core/status.h"
#include "posecast/renderer/png_io.h"

namespace posecast::plot {

/// One coloured series; y values in data units (NaN = no value).
struct Series {
  std::string name;
  std::vector<double> y;
  std::array<uint8_t, 3> colour{0, 0, 0};
};

/// The dissertation's bar colours: blue (VISH), red (VFH), green (AGEX), then grey, orange,
/// purple, teal, pink, olive and navy; index 10 starts again at blue (negative indices wrap too).
std::array<uint8_t, 3> SeriesColour(int index);

/// Draws `text` with its top-left corner at (x, y), `scale` pixels per font pixel.
void DrawText(RgbImage* image, int x, int y, const std::string& text, std::array<uint8_t, 3> colour,
              int scale = 2);
/// Width in pixels of DrawText's output.
int TextWidth(const std::string& text, int scale = 2);

/// Groups of bars: one group per category (x label), one bar per series; y axis from 0.
StatusOr<RgbImage> BarChart(const std::string& title, const std::string& y_label,
                            const std::vector<std::string>& categories,
                            const std::vector<Series>& series);
/// Lines through (x[i], series.y[i]); x ticks at the given x values when `x_ticks_at_points`,
/// else evenly spaced; y axis from 0.
StatusOr<RgbImage> LineChart(const std::string& title, const std::string& x_label,
                             const std::string& y_label, const std::vector<double>& x,
                             const std::vector<Series>& series, bool x_ticks_at_points);

/// A confusion matrix: counts[r][c] = frames of true class r given class c. Rows are labelled
/// "r NAME" on the left, columns by number; a cell's shade is its share of the row (white 0,
/// dark blue 1) with that share in per cent written inside. Fails unless counts is square and
/// matches the labels.
StatusOr<RgbImage> ConfusionChart(const std::string& title, const std::vector<std::string>& labels,
                                  const std::vector<std::vector<long>>& counts);

/// Where PolarChart draws for these series: the plot's centre pixel (column, row), the radius in
/// pixels of its outer circle, the value that circle stands for (NiceAxis of the largest finite
/// value, 1 when there is none) and the spacing of the grid circles. A value v at azimuth a
/// (degrees) is drawn at column centre_x - r sin(a), row centre_y - r cos(a), r = v / value_max *
/// radius_px.
struct PolarFrame {
  int centre_x = 0, centre_y = 0, radius_px = 0;
  double value_max = 1, value_step = 0.2;
};
PolarFrame PolarChartFrame(const std::vector<Series>& series);

/// A polar chart seen from above: one closed curve per series of values (radius, from 0 at the
/// centre) against `azimuth_deg` (0 = in front of the person, drawn at the top; counter-clockwise
/// positive, so 90 is on the left). series[k].y[i] belongs to azimuth_deg[i]; the points are
/// joined in order of azimuth (taken modulo 360), the value varying linearly with azimuth between
/// neighbours (a constant series is a circle), and the last joined to the first. A NaN value
/// leaves out the two joins that touch it. Grid circles carry radius ticks, spokes every 30
/// degrees are labelled 0 .. 330, `radius_label` is written below the plot ("RADIUS: ...") and the
/// legend on the right. Fails on no azimuths or no series, a series whose length differs from
/// the azimuths', a non-finite or repeated (modulo 360) azimuth, or a negative or infinite value.
StatusOr<RgbImage> PolarChart(const std::string& title, const std::vector<double>& azimuth_deg,
                              const std::vector<Series>& series, const std::string& radius_label);

/// One path of a top view: points (x[i], y[i]) in metres, joined in order.
struct PathSeries {
  std::string name;
  std::vector<double> x, y;
  std::array<uint8_t, 3> colour{0, 0, 0};
};

/// A circle drawn on a top view (the person, an obstacle): centre (x, y) and radius in metres,
/// an optional label written beside it.
struct CircleMark {
  double x = 0, y = 0, radius = 0;
  std::string label;
  std::array<uint8_t, 3> colour{0, 0, 0};
};

/// Where PathChart draws: the axes' ranges in metres (whole numbers of `tick_step`, the same
/// length in x and y), the plot square's top-left pixel and side, and the scale, one value for
/// both axes (square pixels).
struct PathFrame {
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1, tick_step = 1;
  int left = 0, top = 0, side_px = 0;
  double px_per_m = 1;
  /// The pixel column of x metres.
  int Column(double x_m) const;
  /// The pixel row of y metres (y grows upwards).
  int Row(double y_m) const;
};
/// The frame PathChart would use for these paths and marks; fails as PathChart does.
StatusOr<PathFrame> PathChartFrame(const std::vector<PathSeries>& paths,
                                   const std::vector<CircleMark>& marks);

/// A top view with equal x and y scales: each path a polyline in its colour with a dot at its
/// first point, each mark a circle outline in its colour with its label, a grid with ticks on
/// both axes ("X (M)", "Y (M)"), and a legend of the paths on the right. The axes cover every
/// point and every mark with a margin. Fails on no paths, a path with no points or with x and y
/// of different lengths, a non-finite coordinate, or a mark with a non-finite centre or a radius
/// that is not positive and finite.
StatusOr<RgbImage> PathChart(const std::string& title, const std::vector<PathSeries>& paths,
                             const std::vector<CircleMark>& marks);

}  // namespace posecast::plot
