#include "colonsim/metrics/trajectory.h"

#include "colonsim/common/error.h"

namespace colonsim::metrics {

const char* EndName(EpisodeEnd end) {
  switch (end) {
    case EpisodeEnd::kCaecum:
      return "caecum";
    case EpisodeEnd::kBackAtStart:
      return "back_at_start";
    case EpisodeEnd::kHorizon:
      return "horizon";
    case EpisodeEnd::kFailure:
      return "failure";
    case EpisodeEnd::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

EpisodeEnd ParseEnd(const std::string& name) {
  for (EpisodeEnd e : AllEnds())
    if (name == EndName(e)) return e;
  throw Error("unknown episode end reason '" + name +
              "'; hint: one of caecum, back_at_start, horizon, failure, interrupted");
}

const std::vector<EpisodeEnd>& AllEnds() {
  static const std::vector<EpisodeEnd> kAll = {EpisodeEnd::kCaecum, EpisodeEnd::kBackAtStart,
                                               EpisodeEnd::kHorizon, EpisodeEnd::kFailure,
                                               EpisodeEnd::kInterrupted};
  return kAll;
}

}  // namespace colonsim::metrics
