// The status line of a long run (training, evaluation): on a terminal one
// line rewritten in place ("\r") at a short interval, in a log a full line at
// a long one, so neither floods. And the ETA in it.
#ifndef COLONSIM_COMMON_PROGRESS_H_
#define COLONSIM_COMMON_PROGRESS_H_

#include <cstdio>
#include <string>

namespace colonsim {

// "12m05s" under an hour, "3h07m" from one; "?" when unknown (NaN, negative
// or over 100 days)
std::string FormatEta(double seconds);

class StatusLine {
 public:
  // lines go to `out`; `tty` says it is a terminal; at least `tty_every_s`
  // (terminal) or `log_every_s` (log) seconds pass between two lines
  StatusLine(std::FILE* out, bool tty, double tty_every_s, double log_every_s);
  // the same on stderr, a terminal when isatty says so
  StatusLine(double tty_every_s, double log_every_s);

  bool tty() const { return tty_; }
  // whether a line is due `elapsed_s` seconds into the run
  bool Due(double elapsed_s) const { return elapsed_s - last_s_ >= every_s_; }
  // prints `text` as the current status (due or not) and notes the time
  void Print(double elapsed_s, const std::string& text);
  // ends a terminal's status line, so what follows starts on a line of its own
  void Finish();

 private:
  std::FILE* out_;
  bool tty_;
  double every_s_;
  double last_s_ = -1e300;
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_PROGRESS_H_
