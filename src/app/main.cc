// colonsim: one headless program for simulating, evaluating and training
// colonoscopy navigation. Every subcommand is added by src/app/cmd_*.cc.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "colonsim/app/commands.h"
#include "colonsim/common/error.h"

namespace colonsim::app {
namespace {
std::atomic<bool> g_stop{false};
void OnStopSignal(int) {
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C (or SIGTERM) quits at once
  std::signal(SIGTERM, SIG_DFL);
}
}  // namespace

const std::atomic<bool>& StopRequested() { return g_stop; }

void InstallStopHandler() {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

}  // namespace colonsim::app

int main(int argc, char** argv) {
  // llvmpipe's own render threads only add overhead at 128 px: each env
  // renders on its own thread instead (the user may still override it)
  setenv("LP_NUM_THREADS", "0", 0);
  CLI::App app{"colonsim: autonomous colonoscopy navigation simulator"};
  app.set_version_flag("--version", COLONSIM_VERSION);
  app.require_subcommand(1);
  colonsim::app::AddColonsCommand(app);
  colonsim::app::AddRenderCommand(app);
  colonsim::app::AddEvalCommand(app);
  colonsim::app::AddSuperviseCommand(app);
  colonsim::app::AddTeleopCommand(app);
  colonsim::app::AddTrainCommand(app);
  colonsim::app::AddSeedsCommand(app);
  colonsim::app::AddCurvesCommand(app);
  colonsim::app::AddBenchCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const colonsim::Error& e) {
    std::fprintf(stderr, "colonsim: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "colonsim: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
