// Top views for a sensor moving around a person: a polar chart of a value against the sensor's
// azimuth and a path chart of sensor paths in the person-centred frame (plot_png.h).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "plot_draw.h"
#include "plot_png.h"

namespace posecast::plot {
namespace {

using namespace draw;  // NOLINT: the primitives are this file's vocabulary

constexpr double kDegToRad = M_PI / 180.0;
constexpr Colour kTickInk{90, 90, 90};

// the polar plot sits at a fixed place whatever the legend holds
constexpr int kPolarCentreX = 320, kPolarCentreY = 340, kPolarRadius = 260;
constexpr int kPolarLegendX = kPolarCentreX + kPolarRadius + 60, kLegendTop = 80;
constexpr int kPolarHeight = 680;

// the path chart's plot square
constexpr int kPathLeft = 90, kPathTop = 60, kPathSide = 560;

std::string Quoted(const std::string& kind, const std::string& title) {
  return kind + " '" + title + "': ";
}

Status CheckPolar(const std::string& title, const std::vector<double>& azimuth_deg,
                  const std::vector<Series>& series, std::vector<double>* wrapped) {
  const std::string at = Quoted("polar chart", title);
  if (azimuth_deg.empty() || series.empty())
    return InvalidArgumentError(at + "no azimuths or no series");
  wrapped->clear();
  for (size_t i = 0; i < azimuth_deg.size(); ++i) {
    if (!std::isfinite(azimuth_deg[i]))
      return InvalidArgumentError(at + "azimuth " + std::to_string(i) + " is not finite");
    double a = std::fmod(azimuth_deg[i], 360.0);
    if (a < 0) a += 360.0;
    if (a >= 360.0) a = 0;  // -1e-17 wraps to 360 in floating point
    wrapped->push_back(a);
  }
  std::vector<double> sorted = *wrapped;
  std::sort(sorted.begin(), sorted.end());
  for (size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i] - sorted[i - 1] < 1e-9)
      return InvalidArgumentError(at + "azimuth " + std::to_string(sorted[i]) +
                                  " deg (modulo 360) is given twice");
  for (const Series& s : series) {
    if (s.y.size() != azimuth_deg.size())
      return InvalidArgumentError(at + "series '" + s.name + "' has " + std::to_string(s.y.size()) +
                                  " values for " + std::to_string(azimuth_deg.size()) +
                                  " azimuths");
    for (size_t i = 0; i < s.y.size(); ++i)
      if (std::isinf(s.y[i]) || s.y[i] < 0)
        return InvalidArgumentError(at + "series '" + s.name + "' value " + std::to_string(i) +
                                    " is " + std::to_string(s.y[i]) +
                                    "; radii must be finite and >= 0 (NaN = no value)");
  }
  return Status::Ok();
}

// the pixel of value v at azimuth a (degrees): 0 at the top, 90 on the left
void PolarPixel(const PolarFrame& f, double a_deg, double v, double* x, double* y) {
  const double r = v / f.value_max * f.radius_px;
  *x = f.centre_x - r * std::sin(a_deg * kDegToRad);
  *y = f.centre_y - r * std::cos(a_deg * kDegToRad);
}

void DrawPolarGrid(RgbImage* im, const PolarFrame& f) {
  const double step = f.value_step;
  const int rings = static_cast<int>(std::lround(f.value_max / step));
  for (int i = 1; i < rings; ++i)
    Ring(im, f.centre_x, f.centre_y, i * step / f.value_max * f.radius_px, 1, kGrid);
  for (int a = 0; a < 360; a += 30) {
    double x, y;
    PolarPixel(f, a, f.value_max, &x, &y);
    Line(im, f.centre_x, f.centre_y, static_cast<int>(std::lround(x)),
         static_cast<int>(std::lround(y)), kGrid);
  }
  Ring(im, f.centre_x, f.centre_y, f.radius_px, 2, kBlack);
  // spoke labels just outside the circle, pushed out by half the label's extent
  for (int a = 0; a < 360; a += 30) {
    const std::string label = std::to_string(a);
    const double s = std::sin(a * kDegToRad), c = std::cos(a * kDegToRad);
    const double out = 10 + std::fabs(s) * TextWidth(label) / 2.0 + std::fabs(c) * 7;
    const double x = f.centre_x - (f.radius_px + out) * s, y = f.centre_y - (f.radius_px + out) * c;
    DrawText(im, static_cast<int>(std::lround(x)) - TextWidth(label) / 2,
             static_cast<int>(std::lround(y)) - 7, label, kBlack);
  }
}

// radius ticks inside each circle, right of the 0-degree spoke, drawn over the curves on a
// white box so that they stay legible where a curve crosses them
void DrawRadiusTicks(RgbImage* im, const PolarFrame& f) {
  const int rings = static_cast<int>(std::lround(f.value_max / f.value_step));
  for (int i = 1; i <= rings; ++i) {
    const int r = static_cast<int>(std::lround(i * f.value_step / f.value_max * f.radius_px));
    const std::string label = TickLabel(i * f.value_step, f.value_step);
    const int x = f.centre_x + 6, y = f.centre_y - r + 6;
    FillRect(im, x - 2, y - 2, x + TextWidth(label) + 1, y + 15, kWhite);
    DrawText(im, x, y, label, kTickInk);
  }
}

void DrawPolarSeries(RgbImage* im, const PolarFrame& f, const std::vector<double>& wrapped,
                     const std::vector<size_t>& order, const Series& s) {
  const size_t n = order.size();
  for (size_t k = 0; k < n && n > 1; ++k) {
    const size_t i = order[k], j = order[(k + 1) % n];
    if (std::isnan(s.y[i]) || std::isnan(s.y[j])) continue;
    const double a0 = wrapped[i], a1 = wrapped[j] + (k + 1 == n ? 360.0 : 0.0);
    // the value varies linearly with azimuth: steps of at most one degree along the arc
    const int steps = std::max(1, static_cast<int>(std::ceil(a1 - a0)));
    double px, py;
    PolarPixel(f, a0, s.y[i], &px, &py);
    for (int t = 1; t <= steps; ++t) {
      const double u = static_cast<double>(t) / steps;
      double x, y;
      PolarPixel(f, a0 + u * (a1 - a0), s.y[i] + u * (s.y[j] - s.y[i]), &x, &y);
      Line(im, static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py)),
           static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)), s.colour, 3);
      px = x;
      py = y;
    }
  }
  for (size_t i = 0; i < wrapped.size(); ++i) {
    if (std::isnan(s.y[i])) continue;
    double x, y;
    PolarPixel(f, wrapped[i], s.y[i], &x, &y);
    const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
    FillRect(im, xi - 3, yi - 3, xi + 3, yi + 3, s.colour);
  }
}

Status CheckPaths(const std::vector<PathSeries>& paths, const std::vector<CircleMark>& marks) {
  if (paths.empty()) return InvalidArgumentError("path chart: no paths");
  for (const PathSeries& p : paths) {
    if (p.x.empty() || p.x.size() != p.y.size())
      return InvalidArgumentError("path chart: path '" + p.name + "' has " +
                                  std::to_string(p.x.size()) + " x and " +
                                  std::to_string(p.y.size()) + " y values (expected equal, >= 1)");
    for (size_t i = 0; i < p.x.size(); ++i)
      if (!std::isfinite(p.x[i]) || !std::isfinite(p.y[i]))
        return InvalidArgumentError("path chart: path '" + p.name + "' point " + std::to_string(i) +
                                    " (" + std::to_string(p.x[i]) + ", " + std::to_string(p.y[i]) +
                                    ") is not finite");
  }
  for (size_t i = 0; i < marks.size(); ++i) {
    const CircleMark& m = marks[i];
    if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.radius) || !(m.radius > 0))
      return InvalidArgumentError("path chart: mark " + std::to_string(i) + " '" + m.label +
                                  "' at (" + std::to_string(m.x) + ", " + std::to_string(m.y) +
                                  ") radius " + std::to_string(m.radius) +
                                  ": expected a finite centre and a finite radius > 0");
  }
  return Status::Ok();
}

// the largest of 1, 2, 2.5 and 5 times a power of ten that is at most `most` (> 0)
double NiceStep(double most) {
  const double mag = std::pow(10.0, std::floor(std::log10(most)));
  for (double f : {5.0, 2.5, 2.0})
    if (f * mag <= most * (1 + 1e-9)) return f * mag;
  return mag;
}

// whole ticks covering [lo, hi]: indices of the first and last tick
void TickRange(double lo, double hi, double step, double* first, double* last) {
  *first = std::floor(lo / step + 1e-9);
  *last = std::ceil(hi / step - 1e-9);
  if (*last <= *first) *last = *first + 1;
}

}  // namespace

PolarFrame PolarChartFrame(const std::vector<Series>& series) {
  double vmax = 0;
  for (const Series& s : series)
    for (double v : s.y)
      if (std::isfinite(v)) vmax = std::max(vmax, v);
  PolarFrame f;
  f.centre_x = kPolarCentreX;
  f.centre_y = kPolarCentreY;
  f.radius_px = kPolarRadius;
  NiceAxis(vmax, &f.value_max, &f.value_step);
  return f;
}

StatusOr<RgbImage> PolarChart(const std::string& title, const std::vector<double>& azimuth_deg,
                              const std::vector<Series>& series, const std::string& radius_label) {
  std::vector<double> wrapped;
  POSECAST_RETURN_IF_ERROR(CheckPolar(title, azimuth_deg, series, &wrapped));
  const PolarFrame f = PolarChartFrame(series);
  std::vector<std::pair<std::string, Colour>> legend;
  for (const Series& s : series) legend.emplace_back(s.name, s.colour);
  const int width = std::max(kPolarLegendX + LegendWidth(legend) + 20, TextWidth(title, 3) + 40);
  const int height = std::max(kPolarHeight, kLegendTop + 20 * static_cast<int>(series.size()) + 20);
  RgbImage im(width, height, 255, 255, 255);
  DrawPolarGrid(&im, f);
  std::vector<size_t> order(azimuth_deg.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return wrapped[a] < wrapped[b]; });
  for (const Series& s : series) DrawPolarSeries(&im, f, wrapped, order, s);
  DrawRadiusTicks(&im, f);
  Legend(&im, kPolarLegendX, kLegendTop, legend);
  DrawText(&im, (width - TextWidth(title, 3)) / 2, 12, title, kBlack, 3);
  const std::string label = "RADIUS: " + radius_label;
  DrawText(&im, std::max(10, kPolarCentreX - TextWidth(label) / 2), kPolarHeight - 40, label,
           kBlack);
  return im;
}

int PathFrame::Column(double x_m) const {
  return left + static_cast<int>(std::lround((x_m - x_min) * px_per_m));
}

int PathFrame::Row(double y_m) const {
  return top + side_px - static_cast<int>(std::lround((y_m - y_min) * px_per_m));
}

StatusOr<PathFrame> PathChartFrame(const std::vector<PathSeries>& paths,
                                   const std::vector<CircleMark>& marks) {
  POSECAST_RETURN_IF_ERROR(CheckPaths(paths, marks));
  double lx = HUGE_VAL, hx = -HUGE_VAL, ly = HUGE_VAL, hy = -HUGE_VAL;
  auto cover = [&](double x0, double x1, double y0, double y1) {
    lx = std::min(lx, x0);
    hx = std::max(hx, x1);
    ly = std::min(ly, y0);
    hy = std::max(hy, y1);
  };
  for (const PathSeries& p : paths)
    for (size_t i = 0; i < p.x.size(); ++i) cover(p.x[i], p.x[i], p.y[i], p.y[i]);
  for (const CircleMark& m : marks)
    cover(m.x - m.radius, m.x + m.radius, m.y - m.radius, m.y + m.radius);
  double span = std::max(hx - lx, hy - ly);
  if (!std::isfinite(span))
    return InvalidArgumentError("path chart: the coordinates span more than can be drawn");
  if (span < 1e-9) {
    // one point: a metre around it
    lx -= 0.5;
    hx += 0.5;
    ly -= 0.5;
    hy += 0.5;
    span = 1;
  }
  // a margin so that nothing lies on the frame
  const double pad = 0.04 * span;
  const double step = NiceStep((span + 2 * pad) / 4);
  double x0, x1, y0, y1;
  TickRange(lx - pad, hx + pad, step, &x0, &x1);
  TickRange(ly - pad, hy + pad, step, &y0, &y1);
  // the same number of ticks on both axes: widen the shorter one on both sides
  const double n = std::max(x1 - x0, y1 - y0);
  const double ex = n - (x1 - x0), ey = n - (y1 - y0);
  x0 -= std::floor(ex / 2);
  x1 += ex - std::floor(ex / 2);
  y0 -= std::floor(ey / 2);
  y1 += ey - std::floor(ey / 2);
  if (!std::isfinite(n * step) || !std::isfinite(x0 * step) || !std::isfinite(x1 * step) ||
      !std::isfinite(y0 * step) || !std::isfinite(y1 * step))
    return InvalidArgumentError("path chart: the coordinates span more than can be drawn");
  PathFrame f;
  f.tick_step = step;
  f.x_min = x0 * step;
  f.x_max = x1 * step;
  f.y_min = y0 * step;
  f.y_max = y1 * step;
  f.left = kPathLeft;
  f.top = kPathTop;
  f.side_px = kPathSide;
  f.px_per_m = kPathSide / (n * step);
  return f;
}

StatusOr<RgbImage> PathChart(const std::string& title, const std::vector<PathSeries>& paths,
                             const std::vector<CircleMark>& marks) {
  POSECAST_ASSIGN_OR_RETURN(const PathFrame f, PathChartFrame(paths, marks));
  std::vector<std::pair<std::string, Colour>> legend;
  for (const PathSeries& p : paths) legend.emplace_back(p.name, p.colour);
  const int legend_x = f.left + f.side_px + 40;
  const int width = std::max(legend_x + std::max(LegendWidth(legend), TextWidth("DOT: START")) + 20,
                             TextWidth(title, 3) + 40);
  const int height =
      std::max(f.top + f.side_px + 80, f.top + 20 * static_cast<int>(paths.size()) + 40);
  RgbImage im(width, height, 255, 255, 255);
  const int bottom = f.top + f.side_px, right = f.left + f.side_px;
  const int ticks = static_cast<int>(std::lround((f.x_max - f.x_min) / f.tick_step));
  const long first_x = std::lround(f.x_min / f.tick_step);
  // x labels on every tick, or on every second (fifth...) one where they would touch
  int widest = 0;
  for (int i = 0; i <= ticks; ++i)
    widest = std::max(widest, TextWidth(TickLabel(f.x_min + i * f.tick_step, f.tick_step)));
  int every = 1;
  while (widest + 16 > every * f.tick_step * f.px_per_m) every = every == 1 ? 2 : every * 5 / 2;
  for (int i = 0; i <= ticks; ++i) {
    const double x = f.x_min + i * f.tick_step, y = f.y_min + i * f.tick_step;
    const int col = f.Column(x), row = f.Row(y);
    Line(&im, col, f.top, col, bottom, kGrid);
    Line(&im, f.left, row, right, row, kGrid);
    Line(&im, col, bottom, col, bottom + 5, kBlack);
    Line(&im, f.left - 5, row, f.left, row, kBlack);
    const std::string xl = TickLabel(x, f.tick_step), yl = TickLabel(y, f.tick_step);
    if ((first_x + i) % every == 0) DrawText(&im, col - TextWidth(xl) / 2, bottom + 10, xl, kBlack);
    DrawText(&im, f.left - 9 - TextWidth(yl), row - 7, yl, kBlack);
  }
  Line(&im, f.left, bottom, right, bottom, kBlack, 2);
  Line(&im, f.left, bottom, f.left, f.top, kBlack, 2);
  for (const CircleMark& m : marks)
    Ring(&im, f.Column(m.x), f.Row(m.y), m.radius * f.px_per_m, 2, m.colour);
  for (const PathSeries& p : paths)
    for (size_t i = 1; i < p.x.size(); ++i)
      Line(&im, f.Column(p.x[i - 1]), f.Row(p.y[i - 1]), f.Column(p.x[i]), f.Row(p.y[i]), p.colour,
           3);
  for (const PathSeries& p : paths) Disc(&im, f.Column(p.x[0]), f.Row(p.y[0]), 5, p.colour);
  // mark labels to the upper right of their circle, or the upper left if they would leave the plot
  for (const CircleMark& m : marks) {
    if (m.label.empty()) continue;
    const double r = m.radius * f.px_per_m * 0.7071;
    int x = static_cast<int>(std::lround(f.Column(m.x) + r)) + 3;
    if (x + TextWidth(m.label) > right - 2)
      x = static_cast<int>(std::lround(f.Column(m.x) - r)) - 3 - TextWidth(m.label);
    DrawText(&im, x, static_cast<int>(std::lround(f.Row(m.y) - r)) - 16, m.label, m.colour);
  }
  Legend(&im, legend_x, f.top, legend);
  DrawText(&im, legend_x, f.top + 20 * static_cast<int>(paths.size()) + 10, "DOT: START", kBlack);
  DrawText(&im, (width - TextWidth(title, 3)) / 2, 12, title, kBlack, 3);
  DrawText(&im, (f.left + right - TextWidth("X (M)")) / 2, bottom + 40, "X (M)", kBlack);
  DrawText(&im, 10, f.top - 22, "Y (M)", kBlack);
  return im;
}

}  // namespace posecast::plot
