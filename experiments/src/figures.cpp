#include <cmath>
#include <filesystem>

#include "plot_png.h"
#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"
#include "posecast/renderer/png_io.h"

namespace posecast {

namespace fs = std::filesystem;

Status WriteProtocolFigures(const ProtocolResult& p, const ExperimentOptions& o,
                            std::vector<std::string>* files) {
  const std::vector<std::string> features = FeaturesOf(p);
  // bar charts per test sequence, plus ALL
  for (const std::string model : {"knn", "svm"}) {
    if (model == std::string("svm") && !o.svm) continue;
    std::vector<plot::Series> series;
    std::vector<std::string> cats;
    for (size_t f = 0; f < features.size(); ++f) {
      const ExperimentRow* r = FindRow(p, features[f], model, o.k);
      if (!r) continue;
      plot::Series s{features[f], {}, plot::SeriesColour(static_cast<int>(f))};
      cats.clear();
      for (size_t q = 0; q < r->report.sequences.size(); ++q) {
        s.y.push_back(r->report.sequences[q].zeta1_m);
        cats.push_back(std::to_string(q));
      }
      s.y.push_back(r->report.overall.zeta1_m);
      cats.push_back("ALL");
      series.push_back(s);
    }
    if (series.empty()) continue;
    const std::string title = model == std::string("knn")
                                  ? "FIG. 2.11: K-NN (K=" + std::to_string(o.k) + "), " + p.name
                                  : "FIG. 2.13: SVM, " + p.name;
    POSECAST_ASSIGN_OR_RETURN(RgbImage im,
                              plot::BarChart(title, "ERROR (M) PER TEST SEQUENCE", cats, series));
    const std::string path =
        (fs::path(o.out_dir) /
         ((model == std::string("knn") ? "fig2_11_knn_" : "fig2_13_svm_") + p.name + ".png"))
            .string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    files->push_back(path);
  }
  // the k sweep
  {
    std::vector<double> x(o.k_sweep.begin(), o.k_sweep.end());
    std::vector<plot::Series> series;
    for (size_t f = 0; f < features.size(); ++f) {
      plot::Series s{features[f], {}, plot::SeriesColour(static_cast<int>(f))};
      for (int k : o.k_sweep) {
        const ExperimentRow* r = FindRow(p, features[f], "knn", k);
        s.y.push_back(r ? r->report.overall.zeta1_m : std::nan(""));
      }
      series.push_back(s);
    }
    if (x.size() >= 2) {
      POSECAST_ASSIGN_OR_RETURN(RgbImage im, plot::LineChart("FIG. 2.12: K SWEEP, " + p.name, "K",
                                                             "OVERALL ERROR (M)", x, series, true));
      const std::string path =
          (fs::path(o.out_dir) / ("fig2_12_k_sweep_" + p.name + ".png")).string();
      POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
      files->push_back(path);
    }
  }
  // zeta_2 curves of every feature x model
  {
    std::vector<double> x;
    for (int i = 0; i < kZeta2Steps; ++i) x.push_back(Zeta2Threshold(i));
    std::vector<plot::Series> series;
    int c = 0;
    for (const std::string model : {"knn", "svm"}) {
      for (size_t f = 0; f < features.size(); ++f, ++c) {
        const ExperimentRow* r = FindRow(p, features[f], model, o.k);
        if (!r) continue;
        plot::Series s{features[f] + " " + model, {}, plot::SeriesColour(static_cast<int>(f))};
        if (model == std::string("svm"))
          for (uint8_t& v : s.colour) v = static_cast<uint8_t>(v + (255 - v) / 2);
        s.y.assign(r->report.overall.zeta2.begin(), r->report.overall.zeta2.end());
        series.push_back(s);
      }
    }
    POSECAST_ASSIGN_OR_RETURN(
        RgbImage im, plot::LineChart("ZETA_2 (POSE ACCURACY), " + p.name, "THRESHOLD D (M)",
                                     "FRACTION OF JOINTS < D", x, series, false));
    const std::string path = (fs::path(o.out_dir) / ("zeta2_" + p.name + ".png")).string();
    POSECAST_RETURN_IF_ERROR(WritePngRgb8(path, im));
    files->push_back(path);
  }
  return Status::Ok();
}

}  // namespace posecast
