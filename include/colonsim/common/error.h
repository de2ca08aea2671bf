// The one exception type colonsim throws for bad input: its message names the
// file or value at fault and ends with a hint, so the CLI can print it as is.
#ifndef COLONSIM_COMMON_ERROR_H_
#define COLONSIM_COMMON_ERROR_H_

#include <stdexcept>
#include <string>

namespace colonsim {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace colonsim

#endif  // COLONSIM_COMMON_ERROR_H_
