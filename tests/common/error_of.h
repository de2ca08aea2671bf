// The message of the colonsim::Error a call throws, for the tests of clear
// errors.
#ifndef COLONSIM_TESTS_COMMON_ERROR_OF_H_
#define COLONSIM_TESTS_COMMON_ERROR_OF_H_

#include <string>

#include "colonsim/common/error.h"

namespace colonsim::test {

// what f() throws as an Error, or "(no error)" if it returns
template <class F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace colonsim::test

#endif  // COLONSIM_TESTS_COMMON_ERROR_OF_H_
