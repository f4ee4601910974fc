#include "studies/contract/kind.hpp"

#include <stdexcept>

namespace beamride::studies {

nlohmann::json StudyKind::run_task(const nlohmann::json&, unsigned, const std::function<bool()>&) const {
  throw std::logic_error("study kind " + name() + " runs no tasks");
}

}  // namespace beamride::studies
