// The evaluation's files: episodes.csv, trajectory_<k>.csv, summary.json, and
// their readers (the trajectory plot reads a trajectory back; the table command
// and the CI regression read summary.json). Every write goes to a temporary
// file that is then renamed over the target, so an interrupted run never
// leaves a half-written file; an unwritable path throws colonsim::Error.
//
// Formats:
//   episodes.csv      header "index,seed,end,<MetricKeys()...>,wall_clock_s,real_time_factor",
//                     one row per episode; NaN is written "nan".
//   trajectory_<k>.csv  header "time_s,x_mm,y_mm,z_mm,qw,qx,qy,qz,ld,detected,a_pitch,a_yaw,
//                     a_roll,reward,max_wall_mm,perforations,progress,insertion_mm_s,
//                     supervision,escapes,outside,cx_mm,cy_mm,cz_mm,light", one row per
//                     step; x_mm..z_mm is the camera (StepRecord::tip_mm), cx_mm..cz_mm
//                     the capsule's centre (center_mm), light the share of the tip light.
//                     The reader finds columns by name; those after progress are
//                     optional (a file without cx_mm gives the camera point as the
//                     centre, one without light full light).
//   summary.json      {"metrics": {key: {"mean", "std", "n"}}, "counts": {...},
//                     "timing": {...}, "config": ..., "version", "episodes", "controller",
//                     "colon"}; "metrics" and "counts" depend only on seed and config.
//                     Doubles are rounded to 10 significant digits (null for NaN).
#ifndef COLONSIM_METRICS_REPORT_H_
#define COLONSIM_METRICS_REPORT_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "colonsim/metrics/metrics.h"
#include "colonsim/metrics/trajectory.h"

#ifndef COLONSIM_VERSION
#define COLONSIM_VERSION "unknown"  // the top-level CMakeLists defines it for every target
#endif

namespace colonsim::metrics {

// what summary.json records about the run besides the numbers
struct RunInfo {
  std::string version = COLONSIM_VERSION;
  std::string controller;
  std::string colon;
  nlohmann::ordered_json config;  // an object, or the config's YAML text as a string
};

// summary.json read back
struct SummaryFile {
  Summary summary;  // metrics, counts and timing
  RunInfo run;
};

// ---------------------------------------------------------------------------
//                               plumbing
// ---------------------------------------------------------------------------

// `v` to 10 significant digits, locale-independent; "nan", "inf", "-inf"
// (colonsim::ParseDouble in common/csv.h reads it back)
std::string FormatDouble(double v);

// "trajectory_<k>.csv" inside `dir`
std::string TrajectoryPath(const std::string& dir, int episode_index);

// ---------------------------------------------------------------------------
//                               episodes.csv
// ---------------------------------------------------------------------------

// the whole file (header + a row per episode)
std::string EpisodesCsvText(const std::vector<EpisodeMetrics>& episodes);
// writes it atomically (call after every episode so Ctrl-C keeps what is done)
void WriteEpisodesCsv(const std::string& path, const std::vector<EpisodeMetrics>& episodes);

// ---------------------------------------------------------------------------
//                             trajectory_<k>.csv
// ---------------------------------------------------------------------------

std::string TrajectoryCsvText(const std::vector<StepRecord>& steps);
void WriteTrajectoryCsv(const std::string& path, const std::vector<StepRecord>& steps);
// reads a trajectory file back (values to 10 significant digits); throws
// Error on a missing file, a missing column or a bad number (naming the row
// and column)
std::vector<StepRecord> ReadTrajectoryCsv(const std::string& path);

// ---------------------------------------------------------------------------
//                               summary.json
// ---------------------------------------------------------------------------

// the deterministic "metrics" section alone (what the determinism check compares)
nlohmann::ordered_json MetricsJson(const Summary& summary);
// the whole document, in fixed key order
nlohmann::ordered_json SummaryJson(const Summary& summary, const RunInfo& run);
// the document as text (2-space indent, trailing newline)
std::string SummaryJsonText(const Summary& summary, const RunInfo& run);
void WriteSummaryJson(const std::string& path, const Summary& summary, const RunInfo& run);
// reads summary.json back (null -> NaN); throws Error on a missing file, bad
// JSON or a missing "metrics" section
SummaryFile ReadSummaryJson(const std::string& path);

}  // namespace colonsim::metrics

#endif  // COLONSIM_METRICS_REPORT_H_
