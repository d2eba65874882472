#include "posecast/experiments/viewpoint_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>

#include "posecast/core/atomic_file.h"
#include "viewpoint_figures.h"

namespace posecast {
namespace {

using json = nlohmann::ordered_json;

struct Tagged {
  int sequence = 0;
  std::string action;
  const LoopFrame* frame = nullptr;
};

// the row of the frames `pick` keeps
ViewpointRow Summarise(const std::string& policy, const std::string& action,
                       const std::vector<Tagged>& frames, int sequences) {
  ViewpointRow r;
  r.policy = policy;
  r.action = action;
  double s = 0, s2 = 0, within = 0;
  std::map<int, double> path;  // per sequence: the last travelled figure
  for (const Tagged& t : frames) {
    if (action != "all" && t.action != action) continue;
    ++r.frames;
    r.failures += t.frame->failure;
    s += t.frame->error_m;
    s2 += t.frame->error_m * t.frame->error_m;
    for (double e : t.frame->joint_error_m) within += e <= 0.2;
    path[t.sequence] = std::max(path[t.sequence], t.frame->travelled_m);
  }
  if (r.frames == 0) return r;
  r.zeta1_m = s / r.frames;
  r.std_m = std::sqrt(std::max(0.0, s2 / r.frames - r.zeta1_m * r.zeta1_m));
  r.zeta2_at_0_2 = within / (r.frames * static_cast<double>(kJointCount));
  double d = 0;
  for (const auto& [q, m] : path) d += m;
  r.distance_m = path.empty() ? 0 : d / static_cast<double>(path.size());
  (void)sequences;
  return r;
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

StatusOr<ViewpointEvalResult> EvaluateViewpoints(Simulation& simulation, const ViewModel& model,
                                                 const ViewpointEvalOptions& o) {
  if (o.out_dir.empty()) return InvalidArgumentError("viewpoint evaluate: no output folder");
  if (o.policies.empty()) return InvalidArgumentError("viewpoint evaluate: no policy to run");
  if (o.truth_every < 1)
    return InvalidArgumentError("viewpoint evaluate: the truth interval must be >= 1 frame");
  POSECAST_RETURN_IF_ERROR(model.Validate());
  POSECAST_RETURN_IF_ERROR(o.loop.limits.Validate());
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) return IoError(o.out_dir + ": cannot create the output folder: " + ec.message());
  for (const SequenceSpec& q : simulation.sequences())
    if (q.action == "all")
      return InvalidArgumentError("viewpoint evaluate: sequence '" + q.name +
                                  "' has the action 'all', the name of the rows over every "
                                  "action; rename it in the scenario");
  POSECAST_ASSIGN_OR_RETURN(const PoseModel pose_model, model.LoadPoseModel());
  POSECAST_ASSIGN_OR_RETURN(
      std::unique_ptr<ViewpointScorer> scorer,
      ViewpointScorer::Create(simulation, pose_model, o.threads, o.min_body_pixels));
  scorer->set_anchor(model.anchor_offset);
  const std::vector<SequenceSpec>& seqs = simulation.sequences();
  const int np = static_cast<int>(o.policies.size());
  // [policy][sequence] loops, and the truth tables
  std::vector<std::vector<std::vector<LoopFrame>>> loops(
      np, std::vector<std::vector<LoopFrame>>(seqs.size()));
  std::vector<TruthTable> truth(seqs.size());
  double loop_seconds = 0;
  int64_t loop_frames = 0;
  for (size_t s = 0; s < seqs.size(); ++s) {
    if (o.log)
      o.log("sequence " + seqs[s].name + ": truth table every " + std::to_string(o.truth_every) +
            " frames");
    POSECAST_ASSIGN_OR_RETURN(
        truth[s], ComputeTruthTable(*scorer, model.grid, static_cast<int>(s), o.truth_every));
    for (int p = 0; p < np; ++p) {
      LoopOptions lo = o.loop;
      const auto t0 = std::chrono::steady_clock::now();
      POSECAST_ASSIGN_OR_RETURN(loops[p][s], RunViewpointLoop(*scorer, model, static_cast<int>(s),
                                                              o.policies[p], lo, &truth[s]));
      const double sec =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (o.policies[p] != ViewpointPolicy::kOracle) {
        loop_seconds += sec;
        loop_frames += static_cast<int64_t>(loops[p][s].size());
      }
      if (o.log)
        o.log("  " + std::string(PolicyName(o.policies[p])) + ": " +
              std::to_string(loops[p][s].size()) + " frames in " + Fixed(sec, 1) + " s");
    }
  }

  ViewpointEvalResult result;
  result.loop_frames_per_s = loop_seconds > 0 ? loop_frames / loop_seconds : 0;
  std::vector<std::string> actions;
  for (const SequenceSpec& q : seqs)
    if (std::find(actions.begin(), actions.end(), q.action) == actions.end())
      actions.push_back(q.action);
  actions.push_back("all");
  // rows, then the reductions against fixed-front and the gap to the oracle on the same frames
  std::map<std::pair<std::string, std::string>, ViewpointRow> by;
  for (int p = 0; p < np; ++p) {
    std::vector<Tagged> tagged;
    for (size_t s = 0; s < seqs.size(); ++s)
      for (const LoopFrame& f : loops[p][s])
        tagged.push_back({static_cast<int>(s), seqs[s].action, &f});
    for (const std::string& a : actions) {
      ViewpointRow r =
          Summarise(PolicyName(o.policies[p]), a, tagged, static_cast<int>(seqs.size()));
      by[{r.policy, a}] = r;
      result.rows.push_back(r);
    }
  }
  for (ViewpointRow& r : result.rows) {
    const auto front = by.find({"fixed-front", r.action});
    if (front != by.end() && front->second.zeta1_m > 0) {
      r.mean_reduction_pct = 100 * (1 - r.zeta1_m / front->second.zeta1_m);
      r.std_reduction_pct = front->second.std_m > 0 ? 100 * (1 - r.std_m / front->second.std_m) : 0;
    }
    const auto oracle = by.find({"oracle", r.action});
    if (oracle != by.end()) r.oracle_gap_m = r.zeta1_m - oracle->second.zeta1_m;
  }

  // the tables: one per action group, one line per policy
  std::string& t = result.table;
  t += "Best-viewpoint selection: " + std::to_string(seqs.size()) + " sequences, estimator " +
       model.estimator + ", grid " + model.grid.ToString() + ", predictor " +
       PredictorName(o.loop.predictor) + ", horizon " + Fixed(model.horizon_s, 2) + " s\n";
  t += "robot: max " + Fixed(o.loop.limits.max_speed_mps, 2) + " m/s, " +
       Fixed(o.loop.limits.max_turn_dps, 0) +
       " deg/s, >= " + Fixed(o.loop.limits.min_distance_m, 2) + " m from the person, height " +
       Fixed(o.loop.limits.min_height_m, 2) + " .. " + Fixed(o.loop.limits.max_height_m, 2) +
       " m\n";
  for (const std::string& a : actions) {
    t += "\n" + a + "\n";
    t += "  policy             zeta1 (m)  std (m)  zeta2@0.2  failures  path (m)  mean -%  "
         "std -%  gap to oracle (m)\n";
    for (const ViewpointRow& r : result.rows) {
      if (r.action != a) continue;
      char line[256];
      std::snprintf(line, sizeof line,
                    "  %-17s  %9.4f  %7.4f  %8.1f%%  %8d  %8.2f  %6.1f%%  %5.1f%%  %17.4f\n",
                    r.policy.c_str(), r.zeta1_m, r.std_m, 100 * r.zeta2_at_0_2, r.failures,
                    r.distance_m, r.mean_reduction_pct, r.std_reduction_pct, r.oracle_gap_m);
      t += line;
    }
  }

  // error against azimuth per action at the grid's distance and height nearest the start
  ViewpointFigureData fig;
  const ViewpointGrid& g = model.grid;
  auto nearest = [](const std::vector<double>& v, double x) {
    int best = 0;
    for (int i = 1; i < static_cast<int>(v.size()); ++i)
      if (std::fabs(v[i] - x) < std::fabs(v[best] - x)) best = i;
    return best;
  };
  const int di = nearest(g.distances_m, o.loop.start.distance_m);
  const int hi = nearest(g.heights_m, o.loop.start.height_m);
  for (int a = 0; a < g.azimuths; ++a) fig.azimuth_deg.push_back(a * g.azimuth_step_deg());
  for (size_t k = 0; k + 1 < actions.size(); ++k) {
    std::vector<double> curve(g.azimuths, std::numeric_limits<double>::quiet_NaN());
    for (int a = 0; a < g.azimuths; ++a) {
      double s = 0;
      int n = 0;
      for (size_t q = 0; q < seqs.size(); ++q) {
        if (seqs[q].action != actions[k]) continue;
        for (const Eigen::VectorXf& row : truth[q].errors) {
          const float e = row[g.index(a, di, hi)];
          if (std::isnan(e)) continue;
          s += e;
          ++n;
        }
      }
      if (n > 0) curve[a] = s / n;
    }
    fig.actions.push_back(actions[k]);
    fig.azimuth_error.push_back(curve);
  }
  fig.policies = o.policies;
  for (size_t q = 0; q < seqs.size(); ++q) {
    fig.sequences.push_back(seqs[q].name);
    fig.frames.emplace_back();
    for (int p = 0; p < np; ++p) fig.frames.back().push_back(loops[p][q]);
  }
  POSECAST_RETURN_IF_ERROR(WriteViewpointFigures(fig, o.out_dir, &result.files));

  json rows = json::array();
  for (const ViewpointRow& r : result.rows)
    rows.push_back({{"policy", r.policy},
                    {"action", r.action},
                    {"frames", r.frames},
                    {"failures", r.failures},
                    {"zeta1_m", r.zeta1_m},
                    {"std_m", r.std_m},
                    {"zeta2_at_0_2", r.zeta2_at_0_2},
                    {"distance_m", r.distance_m},
                    {"mean_reduction_pct", r.mean_reduction_pct},
                    {"std_reduction_pct", r.std_reduction_pct},
                    {"oracle_gap_m", r.oracle_gap_m}});
  json polar = json::object();
  for (size_t k = 0; k < fig.actions.size(); ++k) {
    json v = json::array();
    for (double e : fig.azimuth_error[k]) v.push_back(std::isnan(e) ? json() : json(e));
    polar[fig.actions[k]] = v;
  }
  json doc = {{"format", "posecast-viewpoint"},
              {"version", 1},
              {"estimator", model.estimator},
              {"grid", model.grid.ToString()},
              {"horizon_s", model.horizon_s},
              {"predictor", PredictorName(o.loop.predictor)},
              {"limits",
               {{"max_speed_mps", o.loop.limits.max_speed_mps},
                {"max_turn_dps", o.loop.limits.max_turn_dps},
                {"min_distance_m", o.loop.limits.min_distance_m},
                {"min_height_m", o.loop.limits.min_height_m},
                {"max_height_m", o.loop.limits.max_height_m}}},
              {"seed", o.loop.seed},
              {"rows", rows},
              {"azimuth_deg", fig.azimuth_deg},
              {"azimuth_error_m", polar}};
  const std::string path = o.out_dir + "/results.json";
  POSECAST_RETURN_IF_ERROR(AtomicFile::WriteAll(path, doc.dump(2) + "\n"));
  result.files.insert(result.files.begin(), path);
  return result;
}

}  // namespace posecast
