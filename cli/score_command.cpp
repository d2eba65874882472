// `posecast score`: zeta_1, zeta_2 and per-joint errors of pose predictions against a generated
// sequence's ground truth (posecast/experiments/score.h).
#include <cmath>
#include <cstdio>
#include <string>

#include "cli_commands.h"
#include "posecast/experiments/score.h"

namespace posecast::cli {
namespace {

struct ScoreArgs {
  std::string truth;
  std::string predictions;
  double max_zeta1_m = -1;
  double max_unestimated = -1;
  bool curve = false;
};

Status Score(const ScoreArgs& a) {
  POSECAST_ASSIGN_OR_RETURN(PoseErrorReport report, ScorePredictions(a.truth, a.predictions));
  if (report.overall.frames == 0 && report.overall.unestimated_frames == 0)
    return InvalidArgumentError(a.truth + ": no frame has ground truth to score");
  std::printf("truth:       %s\n", a.truth.c_str());
  std::printf("predictions: %s\n", a.predictions.c_str());
  std::fputs(FormatReport(report, a.curve).c_str(), stdout);
  std::fflush(stdout);
  if (a.max_zeta1_m >= 0 && !(report.overall.zeta1_m <= a.max_zeta1_m)) {
    char msg[160];
    std::snprintf(msg, sizeof msg, "zeta_1 %.4f m exceeds --max-zeta1 %.4f m",
                  report.overall.zeta1_m, a.max_zeta1_m);
    return InvalidArgumentError(msg);
  }
  const int all = report.overall.frames + report.overall.unestimated_frames;
  const double unestimated = all > 0 ? double(report.overall.unestimated_frames) / all : 0;
  if (a.max_unestimated >= 0 && unestimated > a.max_unestimated) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "%d of %d frames (%.4f) were not estimated, more than --max-unestimated %.4f",
                  report.overall.unestimated_frames, all, unestimated, a.max_unestimated);
    return InvalidArgumentError(msg);
  }
  return Status::Ok();
}

}  // namespace

void AddScoreCommands(CLI::App& app, CommandRegistry& registry) {
  CLI::App* score = app.add_subcommand(
      "score", "Score pose predictions against ground truth: zeta_1, zeta_2 at 0.2 m, per joint");
  static ScoreArgs args;
  score->add_option("--truth", args.truth, "Sequence folder with joints.csv, or a folder of them")
      ->required();
  score
      ->add_option("--predictions", args.predictions,
                   "Predictions: CSV (frame, joint, world_x/y/z[, sequence][, status]) or ITOP "
                   "HDF5")
      ->required();
  score->add_option("--max-zeta1", args.max_zeta1_m,
                    "Exit non-zero when the overall zeta_1 exceeds this many metres");
  score
      ->add_option("--max-unestimated", args.max_unestimated,
                   "Exit non-zero when more than this share of the frames (0-1) has no estimate")
      ->check(CLI::Range(0.0, 1.0));
  score->add_flag("--curve", args.curve, "Also print the zeta_2 curve for d = 0 to 0.5 m");
  registry.Bind(score, [] { return Score(args); });
}

}  // namespace posecast::cli
