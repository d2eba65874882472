#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "posecast/experiments/protocol_runner.h"
#include "posecast/experiments/results.h"

namespace posecast {
namespace {

std::string Cell(const ErrorSummary& s) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f (%.3f)", s.zeta1_m, s.zeta1_std_m);
  return buf;
}

}  // namespace

std::string FormatProtocolTables(const ProtocolResult& p, int k) {
  const std::vector<std::string> features = FeaturesOf(p);
  std::ostringstream out;
  for (const std::string model : {"knn", "svm"}) {
    std::vector<const ExperimentRow*> rows;
    for (const std::string& f : features) rows.push_back(FindRow(p, f, model, k));
    if (std::find(rows.begin(), rows.end(), nullptr) != rows.end() || rows.empty()) continue;
    out << (model == std::string("knn") ? "Table 2.2 (k-NN, k = " + std::to_string(k) + ")"
                                        : std::string("Table 2.3 (SVM)"))
        << ", protocol " << p.name << ": " << p.description << "; " << p.train_frames << " train / "
        << p.test_frames << " test frames; error (std) in metres\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-4s %-36s", "case", "test sequence");
    out << buf;
    for (const std::string& f : features) {
      std::snprintf(buf, sizeof buf, " %15s", f.c_str());
      out << buf;
    }
    out << "\n";
    for (size_t q = 0; q < rows[0]->report.sequences.size(); ++q) {
      std::snprintf(buf, sizeof buf, "%-4zu %-36s", q,
                    rows[0]->report.sequences[q].sequence.c_str());
      out << buf;
      for (const ExperimentRow* r : rows) {
        std::snprintf(buf, sizeof buf, " %15s",
                      q < r->report.sequences.size() ? Cell(r->report.sequences[q]).c_str() : "-");
        out << buf;
      }
      out << "\n";
    }
    std::snprintf(buf, sizeof buf, "%-41s", "Overall");
    out << buf;
    for (const ExperimentRow* r : rows) {
      std::snprintf(buf, sizeof buf, " %15s", Cell(r->report.overall).c_str());
      out << buf;
    }
    out << "\n";
    std::snprintf(buf, sizeof buf, "%-41s", "zeta_2 at 0.2 m");
    out << buf;
    for (const ExperimentRow* r : rows) {
      std::snprintf(buf, sizeof buf, " %15.3f", r->report.overall.zeta2_at_20cm());
      out << buf;
    }
    out << "\n\n";
  }
  // k-NN search indexes beside the exact search
  std::vector<std::string> searches;
  for (const ExperimentRow& r : p.rows)
    if (!r.search.empty() &&
        std::find(searches.begin(), searches.end(), r.search) == searches.end())
      searches.push_back(r.search);
  if (!searches.empty()) {
    out << "k-NN search indexes (k = " << k << "), protocol " << p.name
        << ": overall zeta_1 in metres, its change against the exact search, recall@" << k
        << " against the exact neighbours\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "%-10s %8s", "feature", "exact");
    out << buf;
    for (const std::string& s : searches) {
      std::snprintf(buf, sizeof buf, " %26s", s.c_str());
      out << buf;
    }
    out << "\n";
    for (const std::string& f : features) {
      const ExperimentRow* exact = FindRow(p, f, "knn", k);
      if (!exact) continue;
      std::snprintf(buf, sizeof buf, "%-10s %8.4f", f.c_str(), exact->report.overall.zeta1_m);
      out << buf;
      for (const std::string& s : searches) {
        const ExperimentRow* r = FindRow(p, f, "knn", k, s);
        if (r) {
          const double z = r->report.overall.zeta1_m, z0 = exact->report.overall.zeta1_m;
          std::snprintf(buf, sizeof buf, " %8.4f (%+7.4f) r=%5.3f", z, z - z0, r->recall);
        } else {
          std::snprintf(buf, sizeof buf, " %26s", "-");
        }
        out << buf;
      }
      out << "\n";
    }
    out << "\n";
  }
  // the k sweep
  std::set<int> ks;
  for (const ExperimentRow& r : p.rows)
    if (r.model == "knn") ks.insert(r.k);
  if (ks.size() > 1) {
    out << "Fig. 2.12 (k-NN overall error in metres against k), protocol " << p.name << "\n";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-6s", "k");
    out << buf;
    for (const std::string& f : features) {
      std::snprintf(buf, sizeof buf, " %8s", f.c_str());
      out << buf;
    }
    out << "\n";
    for (int k2 : ks) {
      std::snprintf(buf, sizeof buf, "%-6d", k2);
      out << buf;
      for (const std::string& f : features) {
        const ExperimentRow* r = FindRow(p, f, "knn", k2);
        std::snprintf(buf, sizeof buf, " %8.4f", r ? r->report.overall.zeta1_m : std::nan(""));
        out << buf;
      }
      out << "\n";
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace posecast
