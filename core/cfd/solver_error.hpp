// Robustness: a non-physical state or a collapsing time step is an error naming the cell, the time and
// the values — never a silent wrong answer.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "core/cfd/state.hpp"

namespace beamride::cfd {

class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, std::array<int, 3> cell, Vec3 position, double time, long step,
              std::array<double, kNumVars> conserved)
      : std::runtime_error(what),
        cell_(cell),
        position_(position),
        time_(time),
        step_(step),
        conserved_(conserved) {}
  const std::array<int, 3>& cell() const { return cell_; }  // (-1,-1,-1) when no cell is concerned
  const Vec3& position() const { return position_; }
  double time() const { return time_; }
  long step() const { return step_; }
  const std::array<double, kNumVars>& conserved() const { return conserved_; }

 private:
  std::array<int, 3> cell_;
  Vec3 position_;
  double time_;
  long step_;
  std::array<double, kNumVars> conserved_;
};

// Solver::set_body with cut-cell walls on a block where `cells` cells hold fluid on both sides of a wall
// thinner than the cell with too much of it to cover (cut_cell.hpp): an input the block cannot take.
class CutCellsRefused : public std::invalid_argument {
 public:
  CutCellsRefused(const std::string& what, std::size_t cells) : std::invalid_argument(what), cells_(cells) {}
  std::size_t cells() const { return cells_; }

 private:
  std::size_t cells_;
};

}  // namespace beamride::cfd
