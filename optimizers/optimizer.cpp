#include "optimizers/optimizer.hpp"

namespace beamride::opt {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged:
      return "converged";
    case Status::target_reached:
      return "target_reached";
    case Status::max_evaluations:
      return "max_evaluations";
    case Status::max_iterations:
      return "max_iterations";
    case Status::max_time:
      return "max_time";
    case Status::stopped:
      return "stopped";
    case Status::failure:
      return "failure";
  }
  return "unknown";
}

}  // namespace beamride::opt
