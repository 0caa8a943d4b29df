#pragma once
/// \file brain.hpp
/// Perception and the brain (MODEL.md 6-7).
///
/// Every control tick (WorldParams::control_period) each millipede with a brain, in this
/// order: smells (the nearest food within smell_range), feels with its two antennas (thin
/// capsules queried against the obstacles and the other millipedes), then its brain picks
/// the highest-priority mode that wants control and lets it steer (it sets the objective
/// turn; the head turns while its legs swing). Built-in modes, lowest to highest priority:
///   random_walk    (0)  instinct: new random objective turns at random times, from the
///                       world's seeded stream
///   track_food     (10) turn toward the nearest food smelled
///   avoid_obstacle (20) turn away from the side whose antenna touches; it interrupts the
///                       others
/// Users add modes (C++: derive from BrainMode; Python: a subclass of millipede.BrainMode)
/// with their own priority, e.g. flee_predator at 15.

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

namespace millipede {

/// What a millipede senses at a control tick. Angles in rad, + = left; distances in m.
struct Perception {
  double time = 0.0;                 ///< simulated time [s]
  bool touch[2] = {false, false};    ///< antenna touches something: [left, right]
  double touch_distance[2] = {0, 0};  ///< distance along the antenna to the first contact [m] (its length if none)
  bool smells_food = false;          ///< some food within smell_range
  double food_distance = 0.0;        ///< distance from the head to the nearest food [m]
  double food_bearing = 0.0;         ///< direction of the nearest food relative to the head's heading [rad]
  double left_minus_right = 0.0;     ///< smell concentration at the left antenna tip minus the right [1/m^2 units]
  double objective_turn = 0.0;       ///< what is left of the current objective turn [rad]
  double home_distance = 0.0;  ///< distance from the head to home (placement, then last meal) in the ground plane [m]
  double home_bearing = 0.0;  ///< direction of home relative to the head's heading [rad]
  double position[2] = {0.0, 0.0};  ///< where the head is in the ground plane (x, y) [m]
};

/// The door through which a mode steers.
class BrainControl {
 public:
  virtual ~BrainControl() = default;
  /// Sets the objective turn [rad], + = left, relative to the head's heading now.
  virtual void set_objective_turn(double angle) = 0;
  /// A uniform number in [0, 1) from the world's seeded stream.
  virtual double uniform() = 0;
  /// Walks backward (true) or forward (false): the legs push forward and swing back, the
  /// coordination rules mirrored (Millipede::set_walking_backward). It stays so until changed.
  virtual void set_backward(bool backward) = 0;
  /// Shifts gear: the legs' nominal duty factor, in [0.2, 0.85] (Millipede::set_gear; it stays
  /// so until changed). Throws std::invalid_argument naming the value outside the range.
  /// The default refuses (std::logic_error): a control that cannot shift gear.
  virtual void set_gear(double duty) {
    (void)duty;
    throw std::logic_error("BrainControl.set_gear: this control cannot shift gear");
  }
};

/// A mode of the brain: it wants control or not, and steers when it has it.
class BrainMode {
 public:
  virtual ~BrainMode() = default;
  /// Name reported by Millipede::brain_mode().
  virtual std::string name() const = 0;
  /// Higher wins. Built-ins: random_walk 0, track_food 10, avoid_obstacle 20.
  virtual int priority() const = 0;
  /// Whether the mode wants control at this tick.
  virtual bool wants_control(const Perception& p) = 0;
  /// Steers: called when the mode has control at this tick.
  virtual void control(const Perception& p, BrainControl& brain) = 0;
};

/// A mode that steers by commands handed to it between steps (an agent's actions, a script):
/// it wants control at every control tick, so below it nothing steers (give it a priority
/// under avoid_obstacle's 20 to let the built-in modes interrupt it), and applies its last
/// command once, at the first control tick after command() (the objective turn is relative
/// to the heading at that tick). C++ through and through: a world with only such modes steps
/// on any thread without calling out (Python's millipede.CommandMode; the Forage env's agent).
/// Its pending command is not part of World::get_state.
class CommandMode : public BrainMode {
 public:
  explicit CommandMode(std::string name = "agent", int priority = 1000) : name_(std::move(name)), priority_(priority) {}
  /// Hands it a command: turn [rad, + = left] (finite) and walk backward or forward.
  void command(double turn, bool backward) {
    turn_ = turn;
    backward_ = backward;
    pending_ = true;
  }
  /// Whether a command waits for the next control tick.
  bool pending() const { return pending_; }
  std::string name() const override { return name_; }
  int priority() const override { return priority_; }
  bool wants_control(const Perception&) override { return true; }
  void control(const Perception&, BrainControl& brain) override {
    if (!pending_) return;
    brain.set_objective_turn(turn_);
    brain.set_backward(backward_);
    pending_ = false;
  }

 private:
  std::string name_;
  int priority_;
  double turn_ = 0.0;
  bool backward_ = false;
  bool pending_ = false;
};

}  // namespace millipede
