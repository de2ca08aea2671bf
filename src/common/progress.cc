#include "colonsim/common/progress.h"

#include <unistd.h>

#include <cmath>

namespace colonsim {

std::string FormatEta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0 || seconds > 100 * 86400.0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s < 3600)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, s / 60 % 60);
  return buf;
}

StatusLine::StatusLine(std::FILE* out, bool tty, double tty_every_s, double log_every_s)
    : out_(out), tty_(tty), every_s_(tty ? tty_every_s : log_every_s) {}

StatusLine::StatusLine(double tty_every_s, double log_every_s)
    : StatusLine(stderr, isatty(STDERR_FILENO) != 0, tty_every_s, log_every_s) {}

void StatusLine::Print(double elapsed_s, const std::string& text) {
  last_s_ = elapsed_s;
  // trailing spaces on a terminal wipe what a longer previous line left
  std::fprintf(out_, tty_ ? "\r%s   " : "%s\n", text.c_str());
  std::fflush(out_);
}

void StatusLine::Finish() {
  if (tty_ && last_s_ > -1e300) std::fprintf(out_, "\n");
}

}  // namespace colonsim
