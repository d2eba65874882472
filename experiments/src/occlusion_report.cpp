// The occlusion study's tables (errors at 0 and 0.3 by training set, the cut and the cost, the
// part groups, hidden and visible joints) and figures (error against the occluded fraction,
// per-joint errors of hidden and visible joints).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "occlusion_parts.h"
#include "plot_png.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/renderer/png_io.h"

namespace posecast {
namespace {

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

double Zeta(const ExperimentRow* r) { return r ? r->report.overall.zeta1_m : std::nan(""); }

std::string Cell(double v) {
  if (!std::isfinite(v)) return "-";
  char c[32];
  std::snprintf(c, sizeof c, "%.4f", v);
  return c;
}

// "+0.0123 (+12.3%)": d in metres and against `of`
std::string Difference(double d, double of) {
  if (!std::isfinite(d) || !std::isfinite(of) || of <= 0) return "-";
  char c[48];
  std::snprintf(c, sizeof c, "%+.4f (%+.1f%%)", d, 100 * d / of);
  return c;
}

// the models of a feature's rows, in order of first appearance
std::vector<std::string> ModelsOf(const ProtocolResult& p, const std::string& feature) {
  std::vector<std::string> out;
  for (const ExperimentRow& r : p.rows)
    if (r.feature == feature && std::find(out.begin(), out.end(), r.model) == out.end())
      out.push_back(r.model);
  return out;
}

bool HasTraining(const ProtocolResult& p, const std::string& training) {
  for (const ExperimentRow& r : p.rows)
    if (r.variant == training) return true;
  return false;
}

// the whole-body test sets, by increasing target
std::vector<const ProtocolResult*> Levels(const ExperimentResult& result) {
  std::vector<const ProtocolResult*> out;
  for (const ProtocolResult& p : result.protocols)
    if (p.occlusion && p.occlusion->parts.empty()) out.push_back(&p);
  std::sort(out.begin(), out.end(), [](const ProtocolResult* a, const ProtocolResult* b) {
    return a->occlusion->target < b->occlusion->target;
  });
  return out;
}

// each panel's place in a grid of `columns`, on white
RgbImage Tile(const std::vector<RgbImage>& panels, int columns) {
  int w = 0, h = 0;
  for (const RgbImage& p : panels) {
    w = std::max(w, p.width);
    h = std::max(h, p.height);
  }
  const int n = static_cast<int>(panels.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  RgbImage out(cols * w, rows * h, 255, 255, 255);
  for (int i = 0; i < n; ++i) {
    const int ox = (i % cols) * w, oy = (i / cols) * h;
    for (int y = 0; y < panels[i].height; ++y)
      std::copy(panels[i].at(0, y), panels[i].at(0, y) + 3 * panels[i].width, out.at(ox, oy + y));
  }
  return out;
}

constexpr const char* kShortJoints[kJointCount] = {"HEAD",  "NECK",  "R SHO", "L SHO", "R ELB",
                                                   "L ELB", "R WRI", "L WRI", "HIP",   "R HIP",
                                                   "L HIP", "R KNE", "L KNE", "R ANK", "L ANK"};

}  // namespace

const ProtocolResult* OcclusionLevel(const ExperimentResult& result, double level) {
  const ProtocolResult* best = nullptr;
  for (const ProtocolResult* p : Levels(result))
    if (!best || std::abs(p->occlusion->target - level) < std::abs(best->occlusion->target - level))
      best = p;
  return best;
}

const ExperimentRow* OcclusionRow(const ProtocolResult& test, const std::string& feature,
                                  const std::string& model, const std::string& training) {
  for (const ExperimentRow& r : test.rows)
    if (r.feature == feature && r.model == model && r.variant == training) return &r;
  return nullptr;
}

std::string FormatOcclusionTables(const ExperimentResult& result,
                                  const std::vector<std::string>& notes) {
  std::string out = "Occlusion study\n";
  for (const std::string& n : notes) out += "  " + n + "\n";
  char buf[400];
  out +=
      "Test sets: target, measured occluded fraction mean (min - max), frames within the "
      "tolerance\n";
  for (const ProtocolResult& p : result.protocols) {
    if (!p.occlusion) continue;
    const OcclusionTestSet& t = *p.occlusion;
    std::snprintf(buf, sizeof buf, "  %-22s %.2f  %.3f (%.3f - %.3f)  %d/%d within %.2f\n",
                  p.name.c_str(), t.target, t.measured_mean, t.measured_min, t.measured_max,
                  t.within_tolerance, p.test_frames, t.tolerance);
    out += buf;
  }
  const ProtocolResult* zero = OcclusionLevel(result, 0);
  const ProtocolResult* at = OcclusionLevel(result, kOcclusionReportLevel);
  if (!zero || !at || result.protocols.empty()) return out;
  const double l0 = zero->occlusion->target, l3 = at->occlusion->target;
  const bool rec = HasTraining(*at, kOcclusionReconstructed);
  std::vector<const char*> trainings(std::begin(kOcclusionTrainings),
                                     std::end(kOcclusionTrainings));
  if (rec) trainings.push_back(kOcclusionReconstructed);
  std::snprintf(buf, sizeof buf,
                "zeta_1 (m) at occluded fraction %.2f and %.2f by training set (recon: the clean "
                "model on reconstructed VISH, Eq. 4.3-4.4)\n%-10s %-8s",
                l0, l3, "feature", "model");
  out += buf;
  const char* short_names[4] = {"clean", "occl", "mix", "recon"};
  for (double l : {l0, l3})
    for (size_t t = 0; t < trainings.size(); ++t) {
      char head[32];
      std::snprintf(head, sizeof head, "%s@%.2f", short_names[t], l);
      std::snprintf(buf, sizeof buf, " %10s", head);
      out += buf;
    }
  out += "\n";
  const std::vector<std::string> features = FeaturesOf(*at);
  for (const std::string& f : features)
    for (const std::string& m : ModelsOf(*at, f)) {
      std::snprintf(buf, sizeof buf, "%-10s %-8s", f.c_str(), m.c_str());
      out += buf;
      for (const ProtocolResult* p : {zero, at})
        for (const char* t : trainings) {
          std::snprintf(buf, sizeof buf, " %10s", Cell(Zeta(OcclusionRow(*p, f, m, t))).c_str());
          out += buf;
        }
      out += "\n";
    }
  std::snprintf(buf, sizeof buf,
                "Occluded (and mixed) against clean training: the cut at %.2f, error with clean "
                "training minus with occluded (positive: occluded training is better), and the "
                "cost at %.2f, error with occluded training minus with clean (positive: it costs "
                "on clean frames); m, and %% of the clean-trained error\n"
                "%-10s %-8s %20s %20s %20s %20s\n",
                l3, l0, "feature", "model", "occluded: cut", "occluded: cost", "mix: cut",
                "mix: cost");
  out += buf;
  for (const std::string& f : features)
    for (const std::string& m : ModelsOf(*at, f)) {
      const double c3 = Zeta(OcclusionRow(*at, f, m, "clean")),
                   c0 = Zeta(OcclusionRow(*zero, f, m, "clean"));
      const double o3 = Zeta(OcclusionRow(*at, f, m, "occluded")),
                   o0 = Zeta(OcclusionRow(*zero, f, m, "occluded"));
      const double x3 = Zeta(OcclusionRow(*at, f, m, "mix")),
                   x0 = Zeta(OcclusionRow(*zero, f, m, "mix"));
      std::snprintf(buf, sizeof buf, "%-10s %-8s %20s %20s %20s %20s\n", f.c_str(), m.c_str(),
                    Difference(c3 - o3, c3).c_str(), Difference(o0 - c0, c0).c_str(),
                    Difference(c3 - x3, c3).c_str(), Difference(x0 - c0, c0).c_str());
      out += buf;
    }
  // the part groups
  std::vector<const ProtocolResult*> parts;
  for (const ProtocolResult& p : result.protocols)
    if (p.occlusion && !p.occlusion->parts.empty()) parts.push_back(&p);
  if (!parts.empty()) {
    out += "Part groups hidden (zeta_1 in m, clean / occluded / mix training)\n";
    std::snprintf(buf, sizeof buf, "%-10s %-8s", "feature", "model");
    out += buf;
    for (const ProtocolResult* p : parts) {
      std::snprintf(buf, sizeof buf, " %26s", p->name.c_str());
      out += buf;
    }
    out += "\n";
    for (const std::string& f : features)
      for (const std::string& m : ModelsOf(*at, f)) {
        std::snprintf(buf, sizeof buf, "%-10s %-8s", f.c_str(), m.c_str());
        out += buf;
        for (const ProtocolResult* p : parts) {
          const std::string cell = Cell(Zeta(OcclusionRow(*p, f, m, "clean"))) + " / " +
                                   Cell(Zeta(OcclusionRow(*p, f, m, "occluded"))) + " / " +
                                   Cell(Zeta(OcclusionRow(*p, f, m, "mix")));
          std::snprintf(buf, sizeof buf, " %26s", cell.c_str());
          out += buf;
        }
        out += "\n";
      }
  }
  // hidden and visible joints
  std::snprintf(buf, sizeof buf,
                "Joints hidden by an occluder against visible ones at %.2f (mean joint error in "
                "m; hidden joints counted)\n%-10s %-8s %-20s %10s %10s %8s\n",
                l3, "feature", "model", "training", "hidden", "visible", "hidden n");
  out += buf;
  for (const std::string& f : features)
    for (const std::string& m : ModelsOf(*at, f))
      for (const char* t : trainings) {
        const ExperimentRow* r = OcclusionRow(*at, f, m, t);
        if (!r || !r->visibility) continue;
        std::snprintf(buf, sizeof buf, "%-10s %-8s %-20s %10s %10s %8ld\n", f.c_str(), m.c_str(), t,
                      Cell(r->visibility->hidden_mean_m).c_str(),
                      Cell(r->visibility->visible_mean_m).c_str(), r->visibility->hidden_joints);
        out += buf;
      }
  return out;
}

Status WriteOcclusionFigures(const ExperimentOptions& o, ExperimentResult* result) {
  namespace fs = std::filesystem;
  const std::vector<const ProtocolResult*> levels = Levels(*result);
  if (levels.empty()) return Status::Ok();
  auto write = [&](const std::string& name, const RgbImage& im) -> Status {
    const std::string path = (fs::path(o.out_dir) / name).string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    result->files.push_back(path);
    return Status::Ok();
  };
  std::vector<const char*> trainings(std::begin(kOcclusionTrainings),
                                     std::end(kOcclusionTrainings));
  trainings.push_back(kOcclusionReconstructed);
  const std::vector<std::string> features = FeaturesOf(*levels[0]);
  // error against the occluded fraction: one panel per model, one line per training set
  if (levels.size() >= 2) {
    std::vector<double> x;
    for (const ProtocolResult* p : levels) x.push_back(p->occlusion->target);
    for (size_t fi = 0; fi < features.size(); ++fi) {
      const std::string& f = features[fi];
      std::vector<RgbImage> panels;
      for (const std::string& m : ModelsOf(*levels[0], f)) {
        std::vector<plot::Series> series;
        for (size_t t = 0; t < trainings.size(); ++t) {
          if (!OcclusionRow(*levels[0], f, m, trainings[t])) continue;
          plot::Series s{
              Upper(trainings[t]) + " TRAINING", {}, plot::SeriesColour(static_cast<int>(t))};
          if (t == 3) s.name = "CLEAN, RECONSTRUCTED";
          for (const ProtocolResult* p : levels)
            s.y.push_back(Zeta(OcclusionRow(*p, f, m, trainings[t])));
          series.push_back(std::move(s));
        }
        POSECAST_ASSIGN_OR_RETURN(
            RgbImage im, plot::LineChart(Upper(f) + " " + Upper(m) + ": ERROR AGAINST OCCLUSION",
                                         "TARGET OCCLUDED FRACTION OF THE TEST FRAMES",
                                         "ZETA_1 (M)", x, series, true));
        panels.push_back(std::move(im));
      }
      if (panels.empty()) continue;
      std::string name = "occlusion_error_vs_fraction";
      if (fi > 0) {
        std::string lower = f;
        for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        name += "_" + lower;
      }
      POSECAST_RETURN_IF_ERROR(write(name + ".png", Tile(panels, 2)));
    }
  }
  // per joint, hidden against visible, for the first feature and model, over the levels above 0
  const std::string f = features.empty() ? "" : features[0];
  const std::vector<std::string> models = ModelsOf(*levels[0], f);
  if (models.empty()) return Status::Ok();
  const std::string& m = models[0];
  std::vector<plot::Series> series;
  // clean training blue, occluded red; hidden joints dark, visible ones light
  const std::array<uint8_t, 3> colours[4] = {
      {31, 90, 200}, {150, 180, 235}, {200, 30, 30}, {240, 160, 160}};
  int colour = 0;
  for (const char* t : {"clean", "occluded"})
    for (bool hidden : {true, false}) {
      plot::Series s{std::string(t) + (hidden ? " training, hidden" : " training, visible"),
                     std::vector<double>(kJointCount, std::nan("")), colours[colour++]};
      for (int j = 0; j < kJointCount; ++j) {
        double sum = 0;
        long n = 0;
        for (const ProtocolResult* p : levels) {
          if (p->occlusion->target <= 0) continue;
          const ExperimentRow* r = OcclusionRow(*p, f, m, t);
          if (!r || !r->visibility) continue;
          const HiddenVisibleErrors& v = *r->visibility;
          const int count = hidden ? v.hidden_frames[j] : v.visible_frames[j];
          if (count == 0) continue;
          sum += (hidden ? v.hidden_m[j] : v.visible_m[j]) * count;
          n += count;
        }
        if (n > 0) s.y[j] = sum / static_cast<double>(n);
      }
      series.push_back(std::move(s));
    }
  const std::vector<std::string> joints(std::begin(kShortJoints), std::end(kShortJoints));
  POSECAST_ASSIGN_OR_RETURN(
      RgbImage im, plot::BarChart(Upper(f) + " " + Upper(m) + ": HIDDEN AND VISIBLE JOINTS",
                                  "MEAN JOINT ERROR (M), TEST SETS ABOVE 0", joints, series));
  return write("occlusion_joint_errors.png", im);
}

}  // namespace posecast
