// Small PNG charts for the experiment's figures: grouped bar charts (Figs. 2.11, 2.13) and line
// charts (Fig. 2.12, zeta_2 curves), drawn on an RgbImage with a built-in 5 x 7 bitmap font
// (digits, letters shown upper-case, and . - : = ( ) / _ , + % < >).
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

}  // namespace posecast::plot
