#pragma once
/// \file world.hpp
/// The World owns millipedes and steps them; a Millipede is a handle to one creature.
///
/// A step is a fixed sequence of named stages (design.md, "The step"; the Stage enum below,
/// in the order they run; World::profile times each):
///   checkpoint  the rollback's checkpoint, when one is due (design.md, "Rollback")
///   index       the bodies' bounding boxes at t and the grid over them (two or more bodies)
///   control     every control_period: perception, then the brain, of every millipede
///   then for each group of bodies the backend steps together (native: one body each, in
///   insertion order; bullet: all of them):
///     near      one broadphase query per body: the obstacles near it
///     legs      the coordination rules: stance or swing, the swing's angles, touch-downs
///               and lift-offs (the legs' commands to the backend)
///     mechanics the backend (WorldParams.backend; src/mechanics/mechanics.hpp) moves the
///               bodies from t to t + dt: native: loads (gravity, bending, planted legs,
///               ground, obstacles, other millipedes, with their Jacobians), solve (the
///               integrator), update (planted legs' angles and slipping feet); bullet: one
///               Bullet step
///     headings  swinging sections follow their front links, the head its objective;
///               obstacle hits counted
///     check     every node finite and slower than max_speed, or the whole step is
///               rolled back and SimulationError is thrown (the rollback restores the
///               checkpoint, taken at most 32 steps before, and replays the good steps
///               since, bit for bit)
///   other       eating and the recorders
/// and once at the end of each step(n) call: legless, the headings of legless bodies.
/// Nothing on this path allocates: every buffer is sized when a millipede is added.
///
/// A world is stepped by one thread at a time. While it steps, every other use of it that
/// could change it or read something the step changes (from another thread, or from inside
/// the step, e.g. a brain mode calling step()) throws WorldInUseError and changes nothing.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "millipede/brain.hpp"
#include "millipede/params.hpp"
#include "millipede/shapes.hpp"

namespace millipede {

class World;

/// Where and how a millipede is put into a world.
struct Placement {
  /// Head position in the ground plane, x [m], in [-1e6, 1e6]. Default 0.
  double x = 0.0;
  /// Head position in the ground plane, y [m], in [-1e6, 1e6]. Default 0.
  double y = 0.0;
  /// Height of the node centres above the ground plane [m]; unset (the default) puts the
  /// body resting on the ground (node centres at body_width / 2).
  std::optional<double> height;
  /// Heading of the head [rad], counter-clockwise from +x; the body trails behind it. Default 0.
  double heading = 0.0;
  /// Whether the millipede has a brain (default true): perception and brain modes steer it.
  /// Without one it walks toward its objective (set_objective_turn; 0 = straight on).
  bool brain = true;
  /// Legs' initial state: false (the default) plants every leg at angle 0; true draws each
  /// leg's angle uniformly in [-theta_max, theta_max] and its state (stance or swing) with
  /// probability 1/2, independently, from the world's seeded random stream.
  bool random_legs = false;
};

/// A food source on the ground. Eaten (removed, an Event "ate") when a head comes within
/// its millipede's eating_radius of it.
struct Food {
  int id = 0;           ///< id given by World::add_food
  double x = 0.0;       ///< position [m]
  double y = 0.0;       ///< position [m]
  double amount = 1.0;  ///< amount (> 0), weighs its smell
};

/// Something that happened: kind "ate" (millipede ate food).
struct Event {
  double time = 0.0;   ///< [s]
  std::string kind;    ///< "ate"
  int millipede = -1;  ///< index of the millipede
  int food = -1;       ///< id of the food
};

/// Mechanical energy of one millipede [J]. Gravity energy is m g z, relative to z = 0.
struct Energy {
  double kinetic = 0.0;  ///< sum of m |v|^2 / 2 [J]
  double spring = 0.0;   ///< sum of k_s (l - L)^2 / 2 over links [J]
  double gravity = 0.0;  ///< sum of m g z [J]
  double ground = 0.0;   ///< penalty energy of ground contacts, sum of k_g depth^2 / 2 [J]
  double legs = 0.0;     ///< penalty energy of planted legs (foot contact and rigidity) [J]
  double total() const { return kinetic + spring + gravity + ground + legs; }
};

/// Row-major (N x 3) view of node data; row i is node i (0 = head).
using ConstNodeMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>;
/// (N) view of per-section data.
using ConstSectionMap = Eigen::Map<const Eigen::VectorXd>;

/// A handle to one millipede of a World. Owned by the World; valid as long as it is.
class Millipede {
 public:
  Millipede(const Millipede&) = delete;
  Millipede& operator=(const Millipede&) = delete;
  ~Millipede();

  /// Index in the world's insertion order.
  int index() const;
  /// The parameters it was made with.
  const MillipedeParams& params() const;
  /// Number of sections N.
  int segments() const;

  /// Node positions [m], (N x 3), row i = node i, index 0 = head.
  ConstNodeMap positions() const;
  /// Node velocities [m/s], (N x 3).
  ConstNodeMap velocities() const;
  /// Section headings [rad], (N): the head's own heading, the others that of their front link.
  ConstSectionMap headings() const;
  /// Contiguous storage of positions(): 3N doubles, valid for the creature's lifetime.
  const double* positions_data() const;
  /// Contiguous storage of velocities(): 3N doubles.
  const double* velocities_data() const;
  /// Contiguous storage of headings(): N doubles.
  const double* headings_data() const;

  /// Overwrites the node positions [m] (N x 3, row-major, 3N values). Throws
  /// std::invalid_argument on a wrong size or a non-finite value.
  void set_positions(const double* xyz, std::size_t count);
  /// Overwrites the node velocities [m/s] (N x 3, row-major, 3N values).
  void set_velocities(const double* xyz, std::size_t count);
  /// Pins node `node` (0..N-1) where it is: it no longer moves (infinite mass), or frees it.
  void set_pinned(int node, bool pinned = true);
  /// Whether node `node` is pinned.
  bool pinned(int node) const;

  /// Mechanical energy now [J], with the world's gravity and ground.
  Energy energy() const;

  /// Whether the sections carry legs (MillipedeParams::legs).
  bool has_legs() const;
  /// Leg angles [rad], (N x 2) row-major: column 0 left, 1 right, + = forward. 2N doubles.
  const double* leg_angles_data() const;
  /// Leg states, (N x 2): 1 = foot planted (stance), 0 = swing. 2N bytes.
  const std::uint8_t* leg_stance_data() const;
  /// Whether each planted foot slipped in the last step (its horizontal force reached
  /// foot_friction times its normal load), (N x 2): 1 = slipped. 2N bytes.
  const std::uint8_t* leg_slipping_data() const;
  /// Cumulative counts of leg-leg contact onsets of each leg, (N x 2). 2N values.
  const std::int64_t* leg_collisions_data() const;
  /// Hips and feet of the legs now [m]: two (N x 2 x 3) row-major arrays (6N doubles each).
  void leg_geometry(double* hips, double* feet) const;
  /// Sets the objective turn [rad], + = left, relative to the head's current heading: the
  /// head turns toward it at turn_speed while its legs swing (MODEL.md 4).
  void set_objective_turn(double angle);
  /// What is left of the objective turn [rad], + = left.
  double objective_turn() const;
  /// Walks backward (true) or forward (false, the default): backward, every leg pushes
  /// forward and swings back, and the coordination rules are mirrored (a leg's posterior
  /// neighbour is its anterior one); the head still steers (MODEL.md 3-4). A brain sets it
  /// through BrainControl::set_backward.
  void set_walking_backward(bool backward);
  /// Whether it walks backward.
  bool walking_backward() const;
  /// Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle
  /// a leg is planted) to `duty`, in [kMinGear, kMaxGear] = [0.2, 0.85], through the two leg
  /// speeds: swing_speed = S duty, push_speed = S (1 - duty), S = the sum of the
  /// MillipedeParams' push_speed and swing_speed (4 rad/s by default), which it holds
  /// constant (the nominal stepping frequency, within a factor 1.6 over the range, is
  /// S duty (1 - duty) / (2 leg_swing_limit)). A slower gear acts from the next step; a
  /// faster one is shifted into at MillipedeParams::gear_shift_rate (0.17 a second by default:
  /// gear() falls step by step to it). The measured duty runs above the nominal one in the
  /// faster gears (docs/gait.md). A brain sets it through BrainControl::set_gear. Throws
  /// std::invalid_argument naming the value if duty is outside the range or not finite,
  /// std::logic_error if the millipede has no legs.
  void set_gear(double duty);
  /// The nominal duty factor walked now: swing_speed / (push_speed + swing_speed) of
  /// gear_speeds() (during a shift to a faster gear, between the old gear and gear_set()). A
  /// turning head's legs walk in MillipedeParams::turn_gear instead while it is faster, which
  /// this does not show.
  double gear() const;
  /// The gear set: the duty of the last set_gear (the creature's own until then).
  double gear_set() const;
  /// The leg speeds walked now [rad/s]: (push, swing).
  std::pair<double, double> gear_speeds() const;

  /// Whether it has a brain (Placement::brain).
  bool has_brain() const;
  /// How many times its body (a node or a leg) came into contact with an obstacle.
  std::int64_t obstacle_hits() const;
  /// What it sensed at the last control tick (touch, smell).
  const Perception& perception() const;
  /// Name of the brain mode in control at the last control tick ("none" before the first, or
  /// without a brain): "random_walk", "track_food", "avoid_obstacle" or a user mode's name.
  std::string brain_mode() const;
  /// Adds a user mode to the brain; it competes by its priority (built-ins: random_walk 0,
  /// track_food 10, avoid_obstacle 20). Throws std::invalid_argument if there is no brain.
  void add_brain_mode(std::shared_ptr<BrainMode> mode);
  /// Where and how it was put into the world (World::add_millipede's placement).
  const Placement& placement() const;
  /// Number of user brain modes added (add_brain_mode).
  int user_mode_count() const;
  /// User brain mode `i` (0 <= i < user_mode_count(), in the order added); throws
  /// std::out_of_range otherwise.
  const BrainMode& user_mode(int i) const;

  /// Internal: the library's own data of this millipede (opaque outside the library).
  struct Impl;
  Impl& internal() { return *impl_; }
  const Impl& internal() const { return *impl_; }

 private:
  friend class World;
  explicit Millipede(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A history of one millipede sampled every `every` steps (and when made), kept in
/// memory by the World that owns it. Reserve room for the run when making it (World::
/// add_recorder) and the step does not allocate; past that room the buffers grow.
/// Channels: times, node positions, velocities and headings, leg angles, states and
/// collision counts, the brain mode in control, the antennas' touches and the energy.
class Recorder {
 public:
  int millipede() const { return millipede_; }  ///< the recorded millipede's index
  int every() const { return every_; }          ///< sampling interval [steps]
  int segments() const { return n_; }           ///< N
  std::size_t samples() const { return times_.size(); }
  const std::vector<double>& times() const { return times_; }               ///< (T) [s]
  const std::vector<double>& positions() const { return positions_; }       ///< (T x N x 3) [m]
  const std::vector<double>& velocities() const { return velocities_; }     ///< (T x N x 3) [m/s]
  const std::vector<double>& headings() const { return headings_; }         ///< (T x N) [rad]
  const std::vector<double>& leg_angles() const { return leg_angles_; }     ///< (T x N x 2) [rad]
  const std::vector<std::uint8_t>& leg_stance() const { return leg_stance_; }   ///< (T x N x 2)
  const std::vector<std::int64_t>& leg_collisions() const { return collisions_; }  ///< (T x N x 2)
  /// Brain mode in control at each sample, (T): -1 = none, else an index into
  /// brain_mode_names().
  const std::vector<std::int32_t>& brain_modes() const { return brain_modes_; }
  /// Antenna touches at each sample, (T x 2): [left, right], 1 = touching.
  const std::vector<std::uint8_t>& antenna_touch() const { return touch_; }
  /// Energy at each sample [J], (T x 5): kinetic, spring, gravity, ground, legs.
  const std::vector<double>& energies() const { return energies_; }
  /// Names of the brain modes by index (the built-ins, then the millipede's user modes).
  std::vector<std::string> brain_mode_names() const;
  /// Drops the samples taken so far (the room stays reserved).
  void clear();
  /// Takes one sample of `m` at time `t` now (World calls this).
  void sample(const Millipede& m, double t);
  /// Throws WorldInUseError naming `what` if its world is being stepped now (the
  /// buffers may grow under a reader): the Python accessors call it.
  void check_idle(const char* what) const;

 private:
  friend class World;
  Recorder(int millipede, int every, int n, std::size_t reserve, const void* world);
  int millipede_, every_, n_;
  const void* world_;  // the owning World::Impl
  std::vector<double> times_, positions_, velocities_, headings_, leg_angles_, energies_;
  std::vector<std::uint8_t> leg_stance_, touch_;
  std::vector<std::int64_t> collisions_;
  std::vector<std::int32_t> brain_modes_;
};

/// Where World::step's time went (like Box2D's b2Profile): seconds of the steady clock
/// (wall time of the stepping thread) in each stage of a step (world.hpp's list), summed
/// over the steps taken while World::profiling is on, since it was turned on or
/// World::reset_profile was called. All zero while profiling is off (the default: the
/// clock reads cost ~7% of a step of one 20-segment creature: bench_walk).
/// The stages of a step, in the order they run (world.hpp's list; World::profile).
enum class Stage : int {
  checkpoint,  ///< the rollback's checkpoint
  index,       ///< the bodies' boxes and their grid
  control,     ///< perception and the brains, on control ticks
  near,        ///< the obstacles near each body
  legs,        ///< the coordination rules
  mechanics,   ///< the backend's step (native: loads, solve, update)
  headings,    ///< headings and obstacle hits
  check,       ///< the divergence check
  other,       ///< eating and the recorders
  legless,     ///< the headings of legless bodies, once per step(n) call
};

struct Profile {
  double checkpoint = 0.0;  ///< the rollback's checkpoint: the copies of the state it keeps [s]
  double index = 0.0;       ///< the bodies' bounding boxes and the grid over them (two or more bodies) [s]
  double control = 0.0;     ///< perception and the brains, on control ticks [s]
  double near = 0.0;        ///< the obstacles near each body [s]
  double legs = 0.0;        ///< the coordination rules, swing motion, touch-downs and lift-offs [s]
  double mechanics = 0.0;  ///< the backend's step, whole (loads + solve + update, and the contacts between bodies) [s]
  double loads = 0.0;  ///< mechanics: loads and their Jacobians (native backend; 0 under Bullet) [s]
  double solve = 0.0;  ///< mechanics: the integrator (native backend; 0 under Bullet) [s]
  double update = 0.0;  ///< mechanics: planted legs after the integration (native backend; 0 under Bullet) [s]
  double headings = 0.0;  ///< headings and obstacle hits [s]
  double check = 0.0;  ///< the divergence check [s]
  double other = 0.0;  ///< eating and the recorders [s]
  double legless = 0.0;  ///< the headings of legless bodies, once per step(n) call [s]
  double step = 0.0;  ///< all of World::step (the stages above and the rest) [s]
  std::int64_t steps = 0;  ///< steps taken while profiling
  /// mechanics: solves of a body's step repeated while profiling (native backend): a speculative
  /// obstacle contact that its node did not reach, or whose force would pull, taken out, or
  /// one the prediction withheld that its node did not leave put in (MODEL.md 5)
  std::int64_t resolves = 0;
  /// mechanics: leg-steps whose motor was at its torque limit while profiling (Bullet backend: its
  /// hinge motor's impulse at motor_torque_limit dt, off the joint limits; 0 under native). Out of
  /// steps x legs
  std::int64_t motor_capped = 0;

  /// The seconds of stage `s`.
  double& operator[](Stage s) {
    double* const field[] = {&checkpoint, &index,    &control, &near,  &legs,
                             &mechanics,  &headings, &check,   &other, &legless};
    return *field[static_cast<int>(s)];
  }
};

/// What a world holds in memory, part by part (World::memory; like MuJoCo's report of its
/// arena): the bytes of the library's own arrays at their capacity, i.e. what they reserve.
/// Capacity a step has not yet touched (the contacts' records, reserved for the worst
/// case) is reserved but not resident: measured RSS can be lower. The structures of FCL
/// (the obstacles' broadphase tree and shapes) and of the Bullet backend are not counted.
struct Memory {
  /// What a step changes, of every millipede: node positions, velocities and headings,
  /// the legs' state, the brain's, bdf2's history; what World::get_state serialises [bytes]
  std::int64_t state = 0;
  /// The rollback's checkpoint of that state, a copy (a failing step restores it) [bytes]
  std::int64_t backups = 0;
  /// What is fixed once a millipede is added: masses, rest lengths, pinned flags, and each
  /// millipede's block of fixed size (its parameters, models and perception) [bytes]
  std::int64_t models = 0;
  /// Each millipede's own lists and caches: the obstacles near it, its contacts with other
  /// bodies, the antennas' broadphase buffer, its section frames by heading [bytes]
  std::int64_t lists = 0;
  /// The step's working arrays: the legs' scratch, the loads and their Jacobians, the
  /// integrator's workspace, the records of the contacts decided after the solve and the
  /// state before the solve (under the native backend one set, shared by the bodies and
  /// sized to the longest; under Bullet, the legs' scratch is each body's) [bytes]
  std::int64_t scratch = 0;
  /// The world's own arrays: the obstacles' boxes and meshes, the bodies' grid, food and
  /// events [bytes]
  std::int64_t world = 0;
  /// The recorders' samples, at the capacity reserved when each was made [bytes]
  std::int64_t recorders = 0;
  /// The sum of the parts above [bytes].
  std::int64_t total() const { return state + backups + models + lists + scratch + world + recorders; }
};

/// A height-field terrain as set by World::set_height_field (nx = 0: none).
struct HeightField {
  std::vector<double> heights;  ///< (ny x nx) row-major [m] above WorldParams::ground_height
  int nx = 0, ny = 0;  ///< grid points along x and y
  double spacing = 0.0;  ///< [m]
  double x0 = 0.0, y0 = 0.0;  ///< the first point [m]
};

/// The simulated world: parameters, millipedes, time and the seeded random stream.
class World {
 public:
  /// Makes a world; throws std::invalid_argument if `params` is invalid.
  explicit World(const WorldParams& params = WorldParams{});
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World();

  /// The parameters it was made with.
  const WorldParams& params() const;

  /// Adds a millipede and returns its handle (valid for the world's lifetime). Throws
  /// std::invalid_argument on invalid parameters or placement.
  Millipede& add_millipede(const MillipedeParams& params, const Placement& placement = Placement{});
  /// Number of millipedes.
  int millipede_count() const;
  /// Millipede `index` (insertion order); throws std::out_of_range.
  Millipede& millipede(int index);
  const Millipede& millipede(int index) const;

  /// Advances n physics steps of dt (n >= 0). Throws std::invalid_argument if n < 0 and
  /// SimulationError if the run diverges; the world then keeps the state before the
  /// failing step (steps before it are kept).
  void step(std::int64_t n = 1);
  /// Advances up to n steps as step(n) does, asking `stop()` every `poll_every` steps
  /// (>= 1; default 1000): when it returns true the world stops there, at a step
  /// boundary, exactly as if step(k) had been called with the k steps taken, and k is
  /// returned (n if it never stopped). Python's step() and run() answer Ctrl-C with it.
  std::int64_t step_until(std::int64_t n, const std::function<bool()>& stop, std::int64_t poll_every = 1000);
  /// Advances by `seconds` of simulated time [s]: steps_for(seconds) steps.
  void run(double seconds);
  /// The number of steps run(seconds) takes: round(seconds / dt). Throws
  /// std::invalid_argument naming `seconds` if it is negative, not finite, or more than
  /// 2^62 steps.
  std::int64_t steps_for(double seconds) const;
  /// Throws WorldInUseError naming `what` if the world is being stepped now (by any thread).
  void check_idle(const char* what) const;
  /// Whether the world is being stepped now.
  bool stepping() const;
  /// Simulated time [s] = steps * dt.
  double time() const;
  /// Number of steps taken since the world was made.
  std::int64_t step_count() const;

  /// Turns the per-stage timers on or off (default off); turning them on resets them,
  /// turning them off keeps what they measured.
  /// Throws WorldInUseError while the world steps.
  void set_profiling(bool on);
  /// Whether the per-stage timers run.
  bool profiling() const;
  /// Where the time of the steps went since profiling was turned on or reset (a copy).
  Profile profile() const;
  /// Sets every timer of profile() back to zero.
  void reset_profile();
  /// The bytes the world's arrays reserve, part by part (Memory). Throws WorldInUseError
  /// while another thread steps or changes the world (a brain mode of its own step may read it).
  Memory memory() const;

  /// Adds a static obstacle (Box, Sphere, Cylinder or Mesh) and returns its id (0, 1, ... in
  /// insertion order). Throws std::invalid_argument naming the field of a bad shape (a size
  /// <= 0, a NaN centre, a mesh's index out of range or triangle of zero area).
  /// Bodies touch obstacles through contact forces (the ground's contact parameters).
  int add_obstacle(const Shape& shape);
  /// Number of obstacles.
  int obstacle_count() const;
  /// Obstacle `id`; throws std::out_of_range.
  const Shape& obstacle(int id) const;

  /// Sets a height-field terrain: heights [m] above WorldParams::ground_height on a regular
  /// grid of nx (along x) by ny points, `spacing` [m] apart, the first at (x0, y0); row-major
  /// (ny x nx), heights[j nx + i] at (x0 + i spacing, y0 + j spacing); bilinear in between,
  /// flat beyond the edges. Nodes, feet and antennas follow it. Only before any millipede
  /// is added; throws std::invalid_argument naming the field (nx, ny >= 2, spacing > 0,
  /// finite heights, heights.size() == nx ny).
  void set_height_field(const std::vector<double>& heights, int nx, int ny, double spacing, double x0, double y0);
  /// Ground height at (x, y) [m] (the plane, or the terrain).
  double ground_height_at(double x, double y) const;

  /// Adds food at (x, y) [m], each in [-1e6, 1e6], with `amount` in (0, 1e12]; returns its id. Throws
  /// std::invalid_argument naming the field.
  int add_food(double x, double y, double amount = 1.0);
  /// The food not eaten yet, in id order.
  const std::vector<Food>& food() const;
  /// Everything that happened, in order.
  const std::vector<Event>& events() const;

  /// Starts recording millipede `millipede` every `every` steps (>= 1), reserving room for
  /// `seconds` of simulated time; takes a first sample now. The recorder lives as long as
  /// the world. Throws std::invalid_argument on a bad index, interval or duration.
  Recorder& add_recorder(int millipede, int every = 10, double seconds = 60.0);

  /// Serialises everything needed to continue: parameters (to check the target), time,
  /// random stream, every millipede's state. Restoring it and stepping on is bitwise
  /// identical to never stopping.
  std::string get_state() const;
  /// Restores a blob from get_state(). The world must hold the same configuration (same
  /// parameters, same millipedes in the same order); otherwise std::invalid_argument
  /// naming the first difference, and nothing is changed.
  void set_state(const std::string& blob);

  /// The height-field terrain (nx = 0 if none was set).
  HeightField height_field() const;
  /// Every food source ever added, eaten or not, in id order (food() is what is left).
  const std::vector<Food>& food_added() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace millipede
