// colonsim: one headless program for simulating, evaluating and training
// colonoscopy navigation. Every subcommand is added by src/app/cmd_*.cc.
//
// Ctrl-C and SIGTERM end every command within two seconds. Until a command
// calls InstallStopHandler it has nothing finished to keep (loading, a render,
// a benchmark), so the signal ends the process at once with exit code 130.
// After it, the first signal sets the flag its loop polls: the loop writes
// what is finished and returns; a deadline ends the process anyway if that
// takes longer than kStopGrace (a trainer between checkpoints, a mesh still
// loading). The files a run keeps (episodes, summaries, trajectories,
// checkpoints, colon models) are written atomically, so an end at any point
// leaves whole files. A second signal kills at once.
#include <semaphore.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "colonsim/app/commands.h"
#include "colonsim/common/error.h"

namespace colonsim::app {
namespace {

constexpr auto kStopGrace = std::chrono::milliseconds(1000);  // leaves 1 s of the 2 s for teardown on a loaded machine
constexpr int kStoppedExitCode = 130;  // 128 + SIGINT, as shells report it

std::atomic<bool> g_stop{false};
std::atomic<bool> g_polled{false};  // InstallStopHandler was called
sem_t g_signalled;                  // posted by the handler: starts the deadline
// written at the deadline; filled before the deadline thread starts
char g_deadline_message[512];

constexpr char kAtOnceMessage[] = "\ncolonsim: stopped by a signal (nothing finished to keep)\n";

// write(2) is async-signal-safe; stdio is not
void WriteStderr(const char* text, size_t length) {
  while (length > 0) {
    const ssize_t n = write(STDERR_FILENO, text, length);
    if (n <= 0) return;
    text += n;
    length -= static_cast<size_t>(n);
  }
}

void OnStopSignal(int) {
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C (or SIGTERM) kills at once
  std::signal(SIGTERM, SIG_DFL);
  if (!g_polled) {
    WriteStderr(kAtOnceMessage, sizeof kAtOnceMessage - 1);
    _exit(kStoppedExitCode);
  }
  sem_post(&g_signalled);
}

// waits for the first signal, grants the command kStopGrace to finish up,
// then ends the process
void StopDeadline() {
  while (sem_wait(&g_signalled) != 0) {
  }
  std::this_thread::sleep_for(kStopGrace);
  WriteStderr(g_deadline_message, std::strlen(g_deadline_message));
  _exit(kStoppedExitCode);
}

void InstallAtOnceStopHandler() {
  sem_init(&g_signalled, 0, 0);
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
}

}  // namespace

const std::atomic<bool>& StopRequested() { return g_stop; }

void InstallStopHandler(const std::string& kept) {
  static std::once_flag started;
  std::call_once(started, [&kept] {
    std::snprintf(g_deadline_message, sizeof g_deadline_message,
                  "\ncolonsim: stopped by a signal; %s\n", kept.c_str());
    std::thread(StopDeadline).detach();
    g_polled = true;
  });
}

}  // namespace colonsim::app

int main(int argc, char** argv) {
  // llvmpipe's own render threads only add overhead at 128 px: each env
  // renders on its own thread instead (the user may still override it)
  setenv("LP_NUM_THREADS", "0", 0);
  colonsim::app::InstallAtOnceStopHandler();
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
  const auto stopped = [] { return colonsim::app::StopRequested().load(); };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const colonsim::Error& e) {
    // a command that kept its finished work after a stop says so and where
    std::fprintf(stderr, "colonsim: %s%s\n", stopped() ? "" : "error: ", e.what());
    return stopped() ? colonsim::app::kStoppedExitCode : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "colonsim: internal error: %s\n", e.what());
    return 2;
  }
  return stopped() ? colonsim::app::kStoppedExitCode : 0;
}
