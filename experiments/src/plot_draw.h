// Drawing primitives shared by the chart files (plot_png.cpp, plot_polar.cpp); private to
// posecast::experiments. Pixel coordinates are (column, row), row 0 at the top; anything outside
// the image is clipped.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "posecast/renderer/png_io.h"

namespace posecast::plot::draw {

using Colour = std::array<uint8_t, 3>;
constexpr Colour kBlack{0, 0, 0};
constexpr Colour kGrid{220, 220, 220};
constexpr Colour kWhite{255, 255, 255};

/// Sets one pixel; ignores pixels outside the image.
void SetPixel(RgbImage* im, int x, int y, Colour c);
/// Fills the rectangle with corners (x0, y0) and (x1, y1), both included.
void FillRect(RgbImage* im, int x0, int y0, int x1, int y1, Colour c);
/// A straight line from (x0, y0) to (x1, y1) (Bresenham), `thick` pixels wide.
void Line(RgbImage* im, int x0, int y0, int x1, int y1, Colour c, int thick = 1);
/// A filled disc: every pixel whose centre lies within `radius` of (cx, cy).
void Disc(RgbImage* im, double cx, double cy, double radius, Colour c);
/// A circle outline: every pixel whose centre lies within `width` / 2 of the circle of `radius`
/// about (cx, cy).
void Ring(RgbImage* im, double cx, double cy, double radius, double width, Colour c);

/// A "nice" axis maximum `top` (a whole number of `step`s, at least `vmax`) and tick step (1,
/// 2, 2.5 or 5 times a power of ten, about a fifth of vmax); vmax <= 0 or non-finite counts as 1.
void NiceAxis(double vmax, double* top, double* step);
/// `v` with as many decimals as `step` needs (at most 4).
std::string TickLabel(double v, double step);

/// A legend column with its top-left corner at (x, y): one 20 x 12 swatch in each entry's colour
/// and the entry's name beside it, 20 pixels per entry. Returns the width drawn.
int Legend(RgbImage* im, int x, int y, const std::vector<std::pair<std::string, Colour>>& entries);
/// The width Legend draws for these entries.
int LegendWidth(const std::vector<std::pair<std::string, Colour>>& entries);

}  // namespace posecast::plot::draw
