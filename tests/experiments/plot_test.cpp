#include "plot_png.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace posecast::plot {
namespace {

using Colour = std::array<uint8_t, 3>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool Is(const RgbImage& im, int x, int y, Colour c) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return false;
  const uint8_t* p = im.at(x, y);
  return p[0] == c[0] && p[1] == c[1] && p[2] == c[2];
}

// the pixel of value v at azimuth a as the header spells it out
void Pixel(const PolarFrame& f, double a_deg, double v, int* x, int* y) {
  const double r = v / f.value_max * f.radius_px;
  *x = static_cast<int>(std::lround(f.centre_x - r * std::sin(a_deg * M_PI / 180)));
  *y = static_cast<int>(std::lround(f.centre_y - r * std::cos(a_deg * M_PI / 180)));
}

// a failure whose message holds `text`
::testing::AssertionResult FailsWith(const StatusOr<RgbImage>& r, const std::string& text) {
  if (r.ok()) return ::testing::AssertionFailure() << "succeeded; expected '" << text << "'";
  if (r.status().message().find(text) == std::string::npos)
    return ::testing::AssertionFailure()
           << "'" << r.status().message() << "' lacks '" << text << "'";
  return ::testing::AssertionSuccess();
}

const std::vector<double> kQuarters = {0, 90, 180, 270};

TEST(SeriesColour, TenDistinctColoursThenAgain) {
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < i; ++j) EXPECT_NE(SeriesColour(i), SeriesColour(j)) << i << " " << j;
  EXPECT_EQ(SeriesColour(10), SeriesColour(0));
  EXPECT_EQ(SeriesColour(-1), SeriesColour(9));
  EXPECT_EQ(SeriesColour(0), (Colour{31, 90, 200}));  // VISH's blue, as the dissertation's bars
}

TEST(PolarChart, FrameIsNiceAxisOfTheLargestValue) {
  // 0.65 / 5 = 0.13 rounds up to a step of 0.2, four of which cover 0.65
  PolarFrame f = PolarChartFrame({{"A", {0.65, kNaN, 0.1}, SeriesColour(0)}});
  EXPECT_DOUBLE_EQ(f.value_max, 0.8);
  EXPECT_DOUBLE_EQ(f.value_step, 0.2);
  EXPECT_GT(f.radius_px, 100);
  // no finite value: the axis runs to 1
  EXPECT_DOUBLE_EQ(PolarChartFrame({{"A", {kNaN}, SeriesColour(0)}}).value_max, 1.0);
}

TEST(PolarChart, ConstantSeriesIsACircleAtItsRadiusWithZeroAtTheTopAnd90OnTheLeft) {
  const Colour red = SeriesColour(1);
  const Series s{"CONST", {0.65, 0.65, 0.65, 0.65}, red};
  auto im = PolarChart("T", kQuarters, {s}, "ERROR (M)");
  ASSERT_TRUE(im.ok()) << im.status().message();
  const PolarFrame f = PolarChartFrame({s});
  int tx, ty, lx, ly;
  Pixel(f, 0, 0.65, &tx, &ty);
  Pixel(f, 90, 0.65, &lx, &ly);
  EXPECT_EQ(tx, f.centre_x);
  EXPECT_LT(ty, f.centre_y);
  EXPECT_LT(lx, f.centre_x);
  EXPECT_EQ(ly, f.centre_y);
  // up the 0-degree spoke and left along the 90-degree one, the series' colour lies only within
  // the 7-pixel marker at the value's radius
  const int r_top = f.centre_y - ty, r_left = f.centre_x - lx;
  for (int d = 0; d <= f.radius_px + 3; ++d) {
    EXPECT_EQ(Is(*im, f.centre_x, f.centre_y - d, red), std::abs(d - r_top) <= 3) << "up " << d;
    EXPECT_EQ(Is(*im, f.centre_x - d, f.centre_y, red), std::abs(d - r_left) <= 3) << "left " << d;
  }
  // between the points the value is interpolated along the arc, not along a chord; the last
  // point (270) is joined to the first (0 = 360)
  for (double a : {45.0, 135.0, 225.0, 315.0, 300.0}) {
    int x, y, xi, yi, xo, yo;
    Pixel(f, a, 0.65, &x, &y);
    Pixel(f, a, 0.6, &xi, &yi);
    Pixel(f, a, 0.7, &xo, &yo);
    EXPECT_TRUE(Is(*im, x, y, red)) << a;
    EXPECT_FALSE(Is(*im, xi, yi, red)) << a;
    EXPECT_FALSE(Is(*im, xo, yo, red)) << a;
  }
  // inside the outer circle no pixel of the colour is off the curve by more than the marker
  int drawn = 0;
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) {
      const double d = std::hypot(x - f.centre_x, y - f.centre_y);
      if (d > f.radius_px + 2 || !Is(*im, x, y, red)) continue;
      ++drawn;
      EXPECT_LE(std::fabs(d - 0.65 / 0.8 * f.radius_px), 3 * std::sqrt(2.0) + 0.5) << x << "," << y;
    }
  EXPECT_GT(drawn, 2 * M_PI * r_top * 2);  // the whole circle, about 3 pixels thick
}

TEST(PolarChart, FrontIsAtTheTopAndCounterClockwiseSeenFromAbove) {
  // a different value in each direction: 0.7 in front (up), 0.2 at 90 (left), 0.1 behind (down)
  // and 0.4 at 270 (right); value_max 0.8, 260 / 0.8 pixels per unit
  const Colour red = SeriesColour(1);
  const Series s{"A", {0.7, 0.2, 0.1, 0.4}, red};
  auto im = PolarChart("T", kQuarters, {s}, "R");
  ASSERT_TRUE(im.ok()) << im.status().message();
  const PolarFrame f = PolarChartFrame({s});
  ASSERT_DOUBLE_EQ(f.value_max, 0.8);
  const double k = f.radius_px / 0.8;
  auto marker = [&](int x, int y) {  // a 7 x 7 marker centred on (x, y)
    return Is(*im, x - 3, y - 3, red) && Is(*im, x + 3, y + 3, red) && Is(*im, x - 3, y + 3, red);
  };
  const int cx = f.centre_x, cy = f.centre_y;
  EXPECT_TRUE(marker(cx, cy - static_cast<int>(std::lround(0.7 * k))));
  EXPECT_TRUE(marker(cx - static_cast<int>(std::lround(0.2 * k)), cy));
  EXPECT_TRUE(marker(cx, cy + static_cast<int>(std::lround(0.1 * k))));
  EXPECT_TRUE(marker(cx + static_cast<int>(std::lround(0.4 * k)), cy));
  EXPECT_FALSE(marker(cx, cy + static_cast<int>(std::lround(0.7 * k))));
  EXPECT_FALSE(marker(cx + static_cast<int>(std::lround(0.2 * k)), cy));
}

TEST(PolarChart, NaNLeavesAGapAndEachSeriesHasItsColour) {
  const Colour blue = SeriesColour(0), green = SeriesColour(2);
  const Series a{"A", {0.65, kNaN, 0.65, 0.65}, blue}, b{"B", {0.3, 0.3, 0.3, 0.3}, green};
  auto im = PolarChart("T", kQuarters, {a, b}, "ERROR (M)");
  ASSERT_TRUE(im.ok()) << im.status().message();
  const PolarFrame f = PolarChartFrame({a, b});
  auto at = [&](double az, double v, Colour c) {
    int x, y;
    Pixel(f, az, v, &x, &y);
    return Is(*im, x, y, c);
  };
  // the NaN at 90 (on the left) removes 0 .. 90 and 90 .. 180; the right half stays
  EXPECT_FALSE(at(45, 0.65, blue));
  EXPECT_FALSE(at(90, 0.65, blue));
  EXPECT_FALSE(at(135, 0.65, blue));
  EXPECT_TRUE(at(225, 0.65, blue));
  EXPECT_TRUE(at(270, 0.65, blue));
  EXPECT_TRUE(at(315, 0.65, blue));
  EXPECT_TRUE(at(0, 0.65, blue));
  EXPECT_TRUE(at(180, 0.65, blue));
  for (double az : {0.0, 45.0, 135.0, 180.0, 225.0}) EXPECT_TRUE(at(az, 0.3, green)) << az;
  // the legend: each colour outside the plot
  for (Colour c : {blue, green}) {
    int outside = 0;
    for (int y = 0; y < im->height; ++y)
      for (int x = f.centre_x + f.radius_px + 30; x < im->width; ++x) outside += Is(*im, x, y, c);
    EXPECT_GE(outside, 200);  // a 21 x 13 swatch
  }
}

TEST(PolarChart, AzimuthsAreTakenModulo360AndInAnyOrder) {
  const Series sorted{"A", {0.1, 0.4, 0.2, 0.3}, SeriesColour(0)};
  const Series shuffled{"A", {0.3, 0.1, 0.2, 0.4}, SeriesColour(0)};
  auto a = PolarChart("T", kQuarters, {sorted}, "R");
  auto b = PolarChart("T", {-90, 360, 180, 450}, {shuffled}, "R");
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->rgb, b->rgb);
  auto c = PolarChart("T", kQuarters, {{"A", {0.1, 0.4, 0.3, 0.2}, SeriesColour(0)}}, "R");
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->rgb, c->rgb);
}

TEST(PolarChart, RejectsBadInput) {
  const Colour c = SeriesColour(0);
  EXPECT_TRUE(
      FailsWith(PolarChart("T", {0, 90}, {{"A", {1}, c}}, "R"), "'A' has 1 values for 2 azimuths"));
  EXPECT_TRUE(FailsWith(PolarChart("T", {0, 90}, {}, "R"), "no azimuths or no series"));
  EXPECT_TRUE(FailsWith(PolarChart("T", {}, {{"A", {}, c}}, "R"), "no azimuths or no series"));
  EXPECT_TRUE(
      FailsWith(PolarChart("T", {0, kNaN}, {{"A", {1, 1}, c}}, "R"), "azimuth 1 is not finite"));
  EXPECT_TRUE(
      FailsWith(PolarChart("T", {0, kInf}, {{"A", {1, 1}, c}}, "R"), "azimuth 1 is not finite"));
  EXPECT_TRUE(FailsWith(PolarChart("T", {0, 360}, {{"A", {1, 1}, c}}, "R"), "given twice"));
  EXPECT_TRUE(
      FailsWith(PolarChart("T", {0, 90}, {{"A", {1, -0.5}, c}}, "R"), "'A' value 1 is -0.5"));
  EXPECT_TRUE(
      FailsWith(PolarChart("T", {0, 90}, {{"A", {kInf, 1}, c}}, "R"), "'A' value 0 is inf"));
  // the title names the chart in every message
  EXPECT_TRUE(
      FailsWith(PolarChart("FIG. 9", {0}, {{"A", {1, 2}, c}}, "R"), "polar chart 'FIG. 9'"));
}

TEST(PolarChart, OneAzimuthIsADot) {
  auto im = PolarChart("T", {30}, {{"A", {0.5}, SeriesColour(1)}}, "R");
  ASSERT_TRUE(im.ok()) << im.status().message();
  const PolarFrame f = PolarChartFrame({{"A", {0.5}, SeriesColour(1)}});
  int x, y;
  Pixel(f, 30, 0.5, &x, &y);
  EXPECT_TRUE(Is(*im, x, y, SeriesColour(1)));
  Pixel(f, 60, 0.5, &x, &y);
  EXPECT_FALSE(Is(*im, x, y, SeriesColour(1)));
}

PathSeries Path(const std::string& name, std::vector<double> x, std::vector<double> y, int colour) {
  return {name, std::move(x), std::move(y), SeriesColour(colour)};
}

TEST(PathChart, FrameCoversThePointsWithNiceTicksAndEqualScales) {
  // x in [0, 1], y = 0: a 4% margin, at most a quarter of 1.08 per tick gives 0.25; x needs
  // -0.25 .. 1.25 (6 steps) and y -0.25 .. 0.25, widened to 6 steps: -0.75 .. 0.75
  auto f = PathChartFrame({Path("A", {0, 1}, {0, 0}, 0)}, {});
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_DOUBLE_EQ(f->tick_step, 0.25);
  EXPECT_DOUBLE_EQ(f->x_min, -0.25);
  EXPECT_DOUBLE_EQ(f->x_max, 1.25);
  EXPECT_DOUBLE_EQ(f->y_min, -0.75);
  EXPECT_DOUBLE_EQ(f->y_max, 0.75);
  EXPECT_DOUBLE_EQ(f->px_per_m, f->side_px / 1.5);
  EXPECT_EQ(f->Row(f->y_min), f->top + f->side_px);
  EXPECT_EQ(f->Row(f->y_max), f->top);
  EXPECT_EQ(f->Column(f->x_min), f->left);
  EXPECT_EQ(f->Column(f->x_max), f->left + f->side_px);
  // a mark widens the frame: the person's circle at (0, 0), radius 2
  auto g = PathChartFrame({Path("A", {0, 1}, {0, 0}, 0)}, {{0, 0, 2, "PERSON", {0, 0, 0}}});
  ASSERT_TRUE(g.ok());
  EXPECT_LE(g->x_min, -2);
  EXPECT_GE(g->y_max, 2);
}

TEST(PathChart, HorizontalPathIsAHorizontalLineAtItsRow) {
  const Colour blue = SeriesColour(0);
  const std::vector<PathSeries> paths = {Path("A", {0, 1}, {0, 0}, 0)};
  auto im = PathChart("T", paths, {});
  auto f = PathChartFrame(paths, {});
  ASSERT_TRUE(im.ok() && f.ok());
  const int row = f->Row(0);
  EXPECT_EQ(row, f->top + f->side_px / 2);  // y = 0 is the middle of -0.75 .. 0.75
  for (int col = f->Column(0) + 6; col <= f->Column(1); ++col) {
    EXPECT_TRUE(Is(*im, col, row, blue)) << col;
    EXPECT_TRUE(Is(*im, col, row - 1, blue)) << col;  // 3 pixels thick
    EXPECT_TRUE(Is(*im, col, row + 1, blue)) << col;
    EXPECT_FALSE(Is(*im, col, row - 3, blue)) << col;
    EXPECT_FALSE(Is(*im, col, row + 3, blue)) << col;
  }
  EXPECT_FALSE(Is(*im, f->Column(1) + 3, row, blue));
  // the start dot stands out of the line at x = 0, not at x = 1
  EXPECT_TRUE(Is(*im, f->Column(0), row - 4, blue));
  EXPECT_FALSE(Is(*im, f->Column(1), row - 4, blue));
}

TEST(PathChart, UnitStepsInXAndYSpanTheSamePixels) {
  // a frame twice as wide as high: unequal scales would stretch one of the two unit paths
  const Colour blue = SeriesColour(0), red = SeriesColour(1);
  const std::vector<PathSeries> paths = {Path("X", {0, 1}, {0, 0}, 0),
                                         Path("Y", {2, 2}, {0, 1}, 1)};
  auto im = PathChart("T", paths, {});
  auto f = PathChartFrame(paths, {});
  ASSERT_TRUE(im.ok() && f.ok());
  int along_x = 0, along_y = 0;
  for (int col = 0; col < im->width; ++col) along_x += Is(*im, col, f->Row(0), blue);
  for (int row = 0; row < im->height; ++row) along_y += Is(*im, f->Column(2), row, red);
  // each is a metre plus the dot's 5 pixels behind the start and the line's 1 beyond the end
  EXPECT_NEAR(along_x, f->px_per_m + 7, 1.0);
  EXPECT_NEAR(along_y, f->px_per_m + 7, 1.0);
  EXPECT_NEAR(along_x, along_y, 1);
  EXPECT_GT(f->px_per_m, 150);
}

TEST(PathChart, MarksAreCircleOutlinesAtTheirRadius) {
  const Colour grey{90, 90, 90};
  const std::vector<CircleMark> marks = {{0, 0, 0.25, "PERSON", grey}};
  const std::vector<PathSeries> paths = {Path("A", {-2, 2}, {-2, -2}, 0)};
  auto im = PathChart("T", paths, marks);
  auto f = PathChartFrame(paths, marks);
  ASSERT_TRUE(im.ok() && f.ok());
  const int r = static_cast<int>(std::lround(0.25 * f->px_per_m));
  const int cx = f->Column(0), cy = f->Row(0);
  for (auto [dx, dy] : {std::pair{0, -r}, {0, r}, {r, 0}, {-r, 0}})
    EXPECT_TRUE(Is(*im, cx + dx, cy + dy, grey)) << dx << "," << dy;
  EXPECT_FALSE(Is(*im, cx, cy, grey));
  EXPECT_FALSE(Is(*im, cx - r / 2, cy, grey));
  EXPECT_FALSE(Is(*im, cx - r - 4, cy, grey));
}

TEST(PathChart, RejectsBadInput) {
  const PathSeries ok = Path("A", {0, 1}, {0, 0}, 0);
  EXPECT_TRUE(FailsWith(PathChart("T", {}, {}), "no paths"));
  EXPECT_TRUE(
      FailsWith(PathChart("T", {Path("B", {0, 1}, {0}, 0)}, {}), "'B' has 2 x and 1 y values"));
  EXPECT_TRUE(FailsWith(PathChart("T", {Path("B", {}, {}, 0)}, {}), "'B' has 0 x and 0 y values"));
  EXPECT_TRUE(FailsWith(PathChart("T", {Path("B", {0, kNaN}, {0, 0}, 0)}, {}), "'B' point 1"));
  EXPECT_TRUE(FailsWith(PathChart("T", {Path("B", {0, 1}, {kInf, 0}, 0)}, {}), "'B' point 0"));
  EXPECT_TRUE(FailsWith(PathChart("T", {ok}, {{0, 0, 0, "P", {}}}), "mark 0 'P'"));
  EXPECT_TRUE(
      FailsWith(PathChart("T", {ok}, {{0, 0, 1, "", {}}, {0, 0, -1, "Q", {}}}), "mark 1 'Q'"));
  EXPECT_TRUE(FailsWith(PathChart("T", {ok}, {{kNaN, 0, 1, "P", {}}}), "expected a finite centre"));
  EXPECT_TRUE(
      FailsWith(PathChart("T", {Path("B", {-1e308, 1e308}, {0, 0}, 0)}, {}), "span more than"));
}

TEST(PathChart, OnePointAndTheSameInputTwice) {
  const std::vector<PathSeries> paths = {Path("A", {3}, {-2}, 2)};
  auto a = PathChart("T", paths, {});
  auto b = PathChart("T", paths, {});
  ASSERT_TRUE(a.ok() && b.ok()) << a.status().message();
  EXPECT_EQ(a->rgb, b->rgb);
  auto f = PathChartFrame(paths, {});
  ASSERT_TRUE(f.ok());
  EXPECT_LT(f->x_min, 3);
  EXPECT_GT(f->x_max, 3);
  EXPECT_TRUE(Is(*a, f->Column(3), f->Row(-2), SeriesColour(2)));
}

}  // namespace
}  // namespace posecast::plot
