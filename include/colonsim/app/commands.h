// The `colonsim` subcommands; each file src/app/cmd_*.cc adds one.
#ifndef COLONSIM_APP_COMMANDS_H_
#define COLONSIM_APP_COMMANDS_H_

#include <CLI/CLI.hpp>
#include <atomic>
#include <string>
#include <vector>

namespace colonsim::app {

// the flag long commands poll: set by the first Ctrl-C (or SIGTERM) after
// InstallStopHandler; they keep what is finished and stop. Before that call a
// signal ends the process at once (nothing to keep); after it, a command that
// has not returned 1.5 s after the signal is ended then, with `kept` (what
// the files on disk hold) in the message. A second Ctrl-C kills as usual.
const std::atomic<bool>& StopRequested();
void InstallStopHandler(const std::string& kept = "what had finished is kept");

// colons generate | colons info
void AddColonsCommand(CLI::App& app);
// render: one camera view from a point along the centreline
void AddRenderCommand(CLI::App& app);
// eval, table: headless evaluation and its comparison table
void AddEvalCommand(CLI::App& app);
// supervise: the paper's supervision study with a simulated user
void AddSuperviseCommand(CLI::App& app);
// teleop: a window to drive or supervise the capsule by keyboard or joystick
void AddTeleopCommand(CLI::App& app);
// train: PPO in process, with checkpoints and --resume
void AddTrainCommand(CLI::App& app);
// seeds: K trainings, each evaluated, Table I over seeds
void AddSeedsCommand(CLI::App& app);
// redraws <run>/learning_curve.png from its CSV
void PlotLearningCurve(const std::string& run_dir);
// one metric of several runs' learning curves (seeds, a curriculum and its
// branch) on one chart; throws colonsim::Error for a folder without a curve
void PlotRunCurves(const std::vector<std::string>& run_dirs, const std::string& metric,
                   const std::string& png_path);
// curves: PlotRunCurves from the command line
void AddCurvesCommand(CLI::App& app);
// bench world | bench env
void AddBenchCommand(CLI::App& app);

}  // namespace colonsim::app

#endif  // COLONSIM_APP_COMMANDS_H_
