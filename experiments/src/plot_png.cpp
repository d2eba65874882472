#include "plot_png.h"

#include "plot_draw.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace posecast::plot {
namespace draw {

void SetPixel(RgbImage* im, int x, int y, Colour c) {
  if (x < 0 || y < 0 || x >= im->width || y >= im->height) return;
  uint8_t* p = im->at(x, y);
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

void FillRect(RgbImage* im, int x0, int y0, int x1, int y1, Colour c) {
  for (int y = std::min(y0, y1); y <= std::max(y0, y1); ++y)
    for (int x = std::min(x0, x1); x <= std::max(x0, x1); ++x) SetPixel(im, x, y, c);
}

// Bresenham, `thick` pixels wide
void Line(RgbImage* im, int x0, int y0, int x1, int y1, Colour c, int thick) {
  int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
  int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    FillRect(im, x0 - thick / 2, y0 - thick / 2, x0 + (thick - 1) / 2, y0 + (thick - 1) / 2, c);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

void NiceAxis(double vmax, double* top, double* step) {
  if (!(vmax > 0) || !std::isfinite(vmax)) vmax = 1;
  const double raw = vmax / 5;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  *step = (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * mag;
  *top = std::ceil(vmax / *step - 1e-9) * *step;
}

std::string TickLabel(double v, double step) {
  int decimals = 0;
  while (decimals < 4 && std::fabs(step * std::pow(10.0, decimals) -
                                   std::round(step * std::pow(10.0, decimals))) > 1e-6)
    ++decimals;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void Disc(RgbImage* im, double cx, double cy, double radius, Colour c) {
  for (int y = static_cast<int>(std::floor(cy - radius)); y <= std::ceil(cy + radius); ++y)
    for (int x = static_cast<int>(std::floor(cx - radius)); x <= std::ceil(cx + radius); ++x)
      if (std::hypot(x - cx, y - cy) <= radius) SetPixel(im, x, y, c);
}

void Ring(RgbImage* im, double cx, double cy, double radius, double width, Colour c) {
  const double outer = radius + width / 2;
  for (int y = static_cast<int>(std::floor(cy - outer)); y <= std::ceil(cy + outer); ++y)
    for (int x = static_cast<int>(std::floor(cx - outer)); x <= std::ceil(cx + outer); ++x)
      if (std::fabs(std::hypot(x - cx, y - cy) - radius) <= width / 2) SetPixel(im, x, y, c);
}

int LegendWidth(const std::vector<std::pair<std::string, Colour>>& entries) {
  int w = 0;
  for (const auto& e : entries) w = std::max(w, 28 + TextWidth(e.first));
  return w;
}

int Legend(RgbImage* im, int x, int y, const std::vector<std::pair<std::string, Colour>>& entries) {
  for (size_t i = 0; i < entries.size(); ++i) {
    const int yy = y + 20 * static_cast<int>(i);
    FillRect(im, x, yy, x + 20, yy + 12, entries[i].second);
    DrawText(im, x + 28, yy, entries[i].first, kBlack);
  }
  return LegendWidth(entries);
}

}  // namespace draw
namespace {

using namespace draw;  // NOLINT: the primitives are this file's vocabulary

// 5 x 7 glyphs, one byte per row, bit 4 = leftmost column
const std::map<char, std::array<uint8_t, 7>>& Font() {
  static const std::map<char, std::array<uint8_t, 7>> font = {
      {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
      {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
      {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
      {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
      {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
      {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
      {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
      {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
      {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
      {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
      {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
      {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
      {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
      {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
      {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
      {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
      {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
      {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
      {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
      {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
      {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
      {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
      {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
      {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
      {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
      {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
      {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
      {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
      {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
      {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
      {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
      {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
      {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
      {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
      {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
      {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
      {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
      {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
      {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
      {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
      {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
      {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
      {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
      {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
      {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
      {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
      {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
      {'<', {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}},
      {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
  };
  return font;
}

struct Frame {
  int left = 90, right = 30, top = 60, bottom = 80;
  int width = 960, height = 520;
  int x0() const { return left; }
  int x1() const { return width - right; }
  int y0() const { return height - bottom; }  // bottom of the plot area
  int y1() const { return top; }
};

double MaxOf(const std::vector<Series>& series) {
  double m = 0;
  for (const Series& s : series)
    for (double v : s.y)
      if (std::isfinite(v)) m = std::max(m, v);
  return m;
}

// axes, y grid and ticks, title, y label; returns the y axis top value
double DrawAxes(RgbImage* im, const Frame& f, const std::string& title, const std::string& y_label,
                double vmax) {
  double top, step;
  NiceAxis(vmax, &top, &step);
  for (int i = 0; i * step <= top + 1e-12; ++i) {
    const double v = i * step;
    const int y = f.y0() - static_cast<int>(std::lround(v / top * (f.y0() - f.y1())));
    if (i > 0) Line(im, f.x0() + 1, y, f.x1(), y, kGrid);
    Line(im, f.x0() - 5, y, f.x0(), y, kBlack);
    const std::string label = TickLabel(v, step);
    DrawText(im, f.x0() - 9 - TextWidth(label), y - 7, label, kBlack);
  }
  Line(im, f.x0(), f.y0(), f.x1(), f.y0(), kBlack, 2);
  Line(im, f.x0(), f.y0(), f.x0(), f.y1(), kBlack, 2);
  DrawText(im, (f.width - TextWidth(title, 3)) / 2, 12, title, kBlack, 3);
  DrawText(im, 10, f.y1() - 22, y_label, kBlack);
  return top;
}

void DrawLegend(RgbImage* im, const Frame& f, const std::vector<Series>& series) {
  int w = 0;
  for (const Series& s : series) w = std::max(w, TextWidth(s.name));
  const int x = f.x1() - w - 40, y = f.y1() + 8;
  FillRect(im, x - 6, y - 6, f.x1() - 4, y + 20 * static_cast<int>(series.size()) - 2,
           {255, 255, 255});
  for (size_t i = 0; i < series.size(); ++i) {
    const int yy = y + 20 * static_cast<int>(i);
    FillRect(im, x, yy, x + 20, yy + 12, series[i].colour);
    DrawText(im, x + 28, yy, series[i].name, kBlack);
  }
}

}  // namespace

std::array<uint8_t, 3> SeriesColour(int index) {
  static const Colour colours[] = {{31, 90, 200},  {210, 40, 40},  {40, 160, 60}, {130, 130, 130},
                                   {200, 140, 20}, {140, 60, 170}, {0, 150, 160}, {225, 90, 165},
                                   {120, 120, 0},  {20, 30, 100}};
  constexpr int n = sizeof colours / sizeof colours[0];
  return colours[(index % n + n) % n];
}

int TextWidth(const std::string& text, int scale) {
  return static_cast<int>(text.size()) * 6 * scale - (text.empty() ? 0 : scale);
}

void DrawText(RgbImage* image, int x, int y, const std::string& text, std::array<uint8_t, 3> colour,
              int scale) {
  const auto& font = Font();
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
    auto it = font.find(c);
    if (it == font.end()) continue;  // space and unknown characters leave a gap
    const int gx = x + static_cast<int>(i) * 6 * scale;
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (it->second[row] & (0x10 >> col))
          FillRect(image, gx + col * scale, y + row * scale, gx + col * scale + scale - 1,
                   y + row * scale + scale - 1, colour);
  }
}

StatusOr<RgbImage> BarChart(const std::string& title, const std::string& y_label,
                            const std::vector<std::string>& categories,
                            const std::vector<Series>& series) {
  if (categories.empty() || series.empty())
    return InvalidArgumentError("bar chart '" + title + "': no categories or no series");
  for (const Series& s : series)
    if (s.y.size() != categories.size())
      return InvalidArgumentError("bar chart '" + title + "': series '" + s.name + "' has " +
                                  std::to_string(s.y.size()) + " values for " +
                                  std::to_string(categories.size()) + " categories");
  Frame f;
  RgbImage im(f.width, f.height, 255, 255, 255);
  const double top = DrawAxes(&im, f, title, y_label, MaxOf(series) * 1.15);
  const double group = static_cast<double>(f.x1() - f.x0()) / categories.size();
  const double bar = group * 0.8 / series.size();
  int label_scale = 2;
  for (const std::string& c : categories)
    if (TextWidth(c, 2) > group - 2) label_scale = 1;
  for (size_t g = 0; g < categories.size(); ++g) {
    const double gx = f.x0() + g * group + group * 0.1;
    for (size_t s = 0; s < series.size(); ++s) {
      const double v = series[s].y[g];
      if (!std::isfinite(v)) continue;
      const int xa = static_cast<int>(gx + s * bar), xb = static_cast<int>(gx + (s + 1) * bar) - 1;
      const int yt =
          f.y0() - static_cast<int>(std::lround(std::min(v, top) / top * (f.y0() - f.y1())));
      FillRect(&im, xa, yt, std::max(xa, xb), f.y0() - 1, series[s].colour);
    }
    const int cx = static_cast<int>(f.x0() + (g + 0.5) * group);
    DrawText(&im, cx - TextWidth(categories[g], label_scale) / 2, f.y0() + 8, categories[g], kBlack,
             label_scale);
  }
  DrawLegend(&im, f, series);
  return im;
}

StatusOr<RgbImage> LineChart(const std::string& title, const std::string& x_label,
                             const std::string& y_label, const std::vector<double>& x,
                             const std::vector<Series>& series, bool x_ticks_at_points) {
  if (x.size() < 2 || series.empty())
    return InvalidArgumentError("line chart '" + title + "': fewer than 2 points or no series");
  for (const Series& s : series)
    if (s.y.size() != x.size())
      return InvalidArgumentError("line chart '" + title + "': series '" + s.name + "' has " +
                                  std::to_string(s.y.size()) + " values for " +
                                  std::to_string(x.size()) + " x values");
  Frame f;
  RgbImage im(f.width, f.height, 255, 255, 255);
  // headroom above the highest point for the legend (top right)
  const double top = DrawAxes(&im, f, title, y_label, MaxOf(series) * 1.35);
  // x positions: evenly spaced points (k sweep) or a linear axis
  std::vector<int> px(x.size());
  const double xmin = x.front(), xmax = x.back();
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = x_ticks_at_points ? (i + 0.5) / x.size() : (x[i] - xmin) / (xmax - xmin);
    px[i] = f.x0() + static_cast<int>(std::lround(t * (f.x1() - f.x0())));
  }
  auto tick = [&](int xp, const std::string& label) {
    Line(&im, xp, f.y0(), xp, f.y0() + 5, kBlack);
    DrawText(&im, xp - TextWidth(label) / 2, f.y0() + 10, label, kBlack);
  };
  if (x_ticks_at_points) {
    // labels as fine as the points' spacing (1 for whole numbers, 0.1 for thresholds)
    double spacing = 1;
    for (size_t i = 1; i < x.size(); ++i)
      if (x[i] - x[i - 1] > 1e-12) spacing = std::min(spacing, x[i] - x[i - 1]);
    for (size_t i = 0; i < x.size(); ++i) tick(px[i], TickLabel(x[i], spacing));
  } else {
    double xtop, step;
    NiceAxis(xmax - xmin, &xtop, &step);
    for (double v = 0; v <= xmax - xmin + 1e-12; v += step)
      tick(f.x0() + static_cast<int>(std::lround(v / (xmax - xmin) * (f.x1() - f.x0()))),
           TickLabel(xmin + v, step));
  }
  DrawText(&im, (f.x0() + f.x1() - TextWidth(x_label)) / 2, f.y0() + 40, x_label, kBlack);
  for (const Series& s : series) {
    int prev_x = -1, prev_y = -1;
    for (size_t i = 0; i < x.size(); ++i) {
      if (!std::isfinite(s.y[i])) {
        prev_x = -1;
        continue;
      }
      const int y =
          f.y0() - static_cast<int>(std::lround(std::min(s.y[i], top) / top * (f.y0() - f.y1())));
      if (prev_x >= 0) Line(&im, prev_x, prev_y, px[i], y, s.colour, 3);
      if (x_ticks_at_points) FillRect(&im, px[i] - 4, y - 4, px[i] + 4, y + 4, s.colour);
      prev_x = px[i];
      prev_y = y;
    }
  }
  DrawLegend(&im, f, series);
  return im;
}

StatusOr<RgbImage> ConfusionChart(const std::string& title, const std::vector<std::string>& labels,
                                  const std::vector<std::vector<long>>& counts) {
  const int n = static_cast<int>(labels.size());
  if (n < 1 || counts.size() != labels.size())
    return InvalidArgumentError("confusion chart '" + title +
                                "': " + std::to_string(counts.size()) + " rows for " +
                                std::to_string(n) + " labels");
  for (const auto& row : counts)
    if (row.size() != labels.size())
      return InvalidArgumentError("confusion chart '" + title + "': a row is not " +
                                  std::to_string(n) + " long");
  int label_w = 0;
  for (int r = 0; r < n; ++r)
    label_w = std::max(label_w, TextWidth(std::to_string(r + 1) + " " + labels[r]));
  const int cell = 44, left = label_w + 30, top = 90;
  const int width = std::max(left + n * cell + 30, TextWidth(title, 3) + 40);
  const int height = top + n * cell + 60;
  RgbImage im(width, height, 255, 255, 255);
  DrawText(&im, (width - TextWidth(title, 3)) / 2, 12, title, kBlack, 3);
  DrawText(&im, left, top - 44, "GIVEN CLASS (COLUMNS); TRUE CLASS (ROWS)", kBlack);
  for (int r = 0; r < n; ++r) {
    long total = 0;
    for (long v : counts[r]) total += v;
    const std::string name = std::to_string(r + 1) + " " + labels[r];
    DrawText(&im, left - 10 - TextWidth(name), top + r * cell + cell / 2 - 7, name, kBlack);
    const std::string col = std::to_string(r + 1);
    DrawText(&im, left + r * cell + (cell - TextWidth(col)) / 2, top - 20, col, kBlack);
    for (int c = 0; c < n; ++c) {
      const double share = total > 0 ? static_cast<double>(counts[r][c]) / total : 0.0;
      const auto shade = [&](int white, int full) {
        return static_cast<uint8_t>(std::lround(white + (full - white) * share));
      };
      const Colour fill{shade(255, 20), shade(255, 60), shade(255, 160)};
      const int x0 = left + c * cell, y0 = top + r * cell;
      FillRect(&im, x0, y0, x0 + cell - 2, y0 + cell - 2, fill);
      if (counts[r][c] > 0) {
        const std::string pct = std::to_string(static_cast<int>(std::lround(100 * share)));
        const Colour ink = share > 0.5 ? Colour{255, 255, 255} : kBlack;
        DrawText(&im, x0 + (cell - 2 - TextWidth(pct)) / 2, y0 + cell / 2 - 8, pct, ink);
      }
    }
  }
  return im;
}

}  // namespace posecast::plot
