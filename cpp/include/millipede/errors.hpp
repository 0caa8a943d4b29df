#pragma once
/// \file errors.hpp
/// The kinds of error the library raises.
///
/// - Bad input (a parameter out of range, a NaN, an unknown name, a foreign state blob)
///   throws std::invalid_argument (Python: ValueError) whose message names the field and
///   the value, e.g. "MillipedeParams.segment_mass must be > 0 (got -1)".
/// - A run that diverges throws SimulationError (Python: millipede.SimulationError, a
///   RuntimeError). The world is left at its last finite state: the step that failed is
///   rolled back as a whole.
/// - A world used while it steps (from another thread, or re-entrantly from a brain mode
///   that steps or changes its own world) throws WorldInUseError (Python:
///   millipede.WorldInUseError, a RuntimeError); the world is not touched by the refused call.
/// - A long step(n) asked to stop early (Ctrl-C in Python) stops at a step boundary.

#include <stdexcept>
#include <string>

namespace millipede {

/// A simulation step produced a non-finite or runaway state. The world keeps the state
/// it had before the failing step.
class SimulationError : public std::runtime_error {
 public:
  SimulationError(const std::string& message, double time, int millipede, int node)
      : std::runtime_error(message), time_(time), millipede_(millipede), node_(node) {}
  /// Simulated time [s] of the last good state (the world's time after the error).
  double time() const noexcept { return time_; }
  /// Index of the millipede that diverged (insertion order), -1 if none in particular.
  int millipede() const noexcept { return millipede_; }
  /// Index of the first node found diverged (0 = head), -1 if none in particular.
  int node() const noexcept { return node_; }

 private:
  double time_;
  int millipede_;
  int node_;
};

/// A world was used while it is being stepped: from a second thread, or from inside its
/// own step (a brain mode that calls step() or changes the world). The refused call
/// changes nothing.
class WorldInUseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace millipede
