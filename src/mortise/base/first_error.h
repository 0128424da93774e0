#pragma once
// The error of the lowest-numbered failing item of a parallel loop, so that the message does not
// depend on thread scheduling: record() from inside the loop, rethrow() after it.
#include <limits>
#include <string>

#include "mortise/base/error.h"
#include "mortise/base/types.h"

namespace mortise {

struct FirstError {
  Index item = std::numeric_limits<Index>::max();
  std::string message;
  void record(Index i, const char* what) {
#pragma omp critical(mortise_first_error)
    if (i < item) {
      item = i;
      message = what;
    }
  }
  void rethrow() const {
    if (!message.empty()) throw Error(message);
  }
};

}  // namespace mortise
