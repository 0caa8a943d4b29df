#pragma once
/// \file params.hpp
/// Parameters: plain value types with SI defaults, checked by validate().
///
/// Parameters (the model) are kept apart from state (what changes on a step). Each
/// struct lists its fields once, in `fields()`, with a name and a docstring (unit and
/// default); serialisation, comparison of state blobs, the Python properties and their
/// docstrings are all generated from that one list, so a new field is added in one place.

#include <cstdint>
#include <string>
#include <vector>

namespace millipede {

/// Time integrator of the body (MODEL.md section 2).
enum class Integrator : std::int32_t {
  implicit =
      0,  ///< linearised backward Euler, full spring Jacobian (and bending's: WorldParams::implicit_bending), O(N) block solve
  implicit_scalar = 1,  ///< the paper's scheme (eqs. 8-13): one scalar tridiagonal matrix, O(N) Thomas solve
  explicit_euler = 2,  ///< the paper's eqs. 6-7 (symplectic Euler); Python name "explicit"
  bdf2 = 3,  ///< linearised second-order BDF, the same Jacobians and O(N) solve as implicit
};

/// Mechanics backend: who simulates the bodies, legs and contacts (MODEL.md 9).
enum class Backend : std::int32_t {
  native = 0,  ///< the library's own dynamics (the chosen Integrator)
  bullet = 1,  ///< Bullet Physics, double precision (only in builds with Bullet; MODEL.md 9)
};

/// Which way the legs' metachronal wave travels (MillipedeParams::wave, docs/gait.md).
enum class Wave : std::int32_t {
  direct = 0,  ///< tail to head (millipedes): the anterior leg of a touching pair yields, the tail paces
  retrograde = 1,  ///< head to tail (centipedes): the posterior leg yields, the head paces
};

/// How the two legs of a section step (MillipedeParams::pairing, docs/gait.md).
enum class Pairing : std::int32_t {
  in_phase = 0,  ///< together (millipedes)
  antiphase = 1,  ///< half a cycle apart (centipedes)
};

/// How a planted foot whose force leaves the friction cone slides (MillipedeParams::foot_slip,
/// MODEL.md 3).
enum class FootSlip : std::int32_t {
  motor = 0,  ///< after the step, to where its leg has turned at push_speed, at reach r0
  coulomb = 1,  ///< its force held on the friction cone, the foot sliding along it as the force balance gives
};

/// When the coordination rules' events fall in a step (MillipedeParams::rule_timing, MODEL.md 3).
enum class RuleTiming : std::int32_t {
  start = 0,  ///< as the state at the start of the step says: an event between two steps waits for the next
  midstep = 1,  ///< as the state half a step on would say: an event falls at the step nearest to it
};

/// "direct" or "retrograde".
const char* to_string(Wave wave);
/// "in_phase" or "antiphase".
const char* to_string(Pairing pairing);
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Wave parse_wave(const std::string& name, const char* field = "MillipedeParams.wave");
/// "motor" or "coulomb".
const char* to_string(FootSlip slip);
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
FootSlip parse_foot_slip(const std::string& name, const char* field = "MillipedeParams.foot_slip");
/// "start" or "midstep".
const char* to_string(RuleTiming timing);
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
RuleTiming parse_rule_timing(const std::string& name, const char* field = "MillipedeParams.rule_timing");
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Pairing parse_pairing(const std::string& name, const char* field = "MillipedeParams.pairing");

/// Name used in Python and in messages: "implicit", "implicit_scalar", "explicit", "bdf2".
const char* to_string(Integrator integrator);
/// "native" or "bullet".
const char* to_string(Backend backend);
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Integrator parse_integrator(const std::string& name, const char* field = "WorldParams.integrator");
/// Whether this build has `backend` ("bullet" needs Bullet at build time).
bool backend_available(Backend backend);
/// Names of the backends this build has, "native" first.
std::vector<std::string> available_backends();
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Backend parse_backend(const std::string& name, const char* field = "WorldParams.backend");

/// The most sections a millipede may have (MillipedeParams::segments): a section holds
/// about 1.1 kB, so 10^6 of them take about a gigabyte.
inline constexpr int kMaxSegments = 1000000;

/// Parameters of one millipede: body, legs, gait. Units SI; index 0 is the head.
/// Every number has a finite range (validate() refuses values outside it, naming the
/// field): wide enough for any physical millipede or robot, narrow enough that no product
/// of parameters leaves the range of doubles.
/// Every field's docstring (unit, rule, default) is in fields() below.
struct MillipedeParams {
  // body (MODEL.md 1)
  int segments = 20;  ///< sections (mass nodes) N
  double segment_length = 0.01;  ///< link rest length L [m]
  double segment_mass = 0.002;  ///< node mass [kg]
  double spring_stiffness = 40.0;  ///< link stiffness k_s [N/m]
  double spring_damping = 0.1;  ///< link damping k_d [N s/m]
  double body_width = 0.008;  ///< body width [m]; nodes touch the ground as spheres of radius width/2
  double bending_stiffness = 2e-3;  ///< stiffness of the body against bending at a node [N m]
  // legs (MODEL.md 3)
  bool legs = true;  ///< whether the sections carry legs
  double leg_length = 0.03;  ///< rigid leg length [m]
  double standing_height = 0.01;  ///< node height on planted legs [m]: sets the leg's elevation
  double leg_swing_limit = 0.3490658503988659;  ///< theta_max [rad] (20 degrees)
  double push_speed = 1.0;  ///< stance angular speed, backward [rad/s]
  double swing_speed = 3.0;  ///< swing angular speed, forward [rad/s]
  double swing_lift = 0.004;  ///< foot lift in swing [m]
  double leg_radius = 0.0005;  ///< leg capsule radius [m]
  double foot_stiffness = 20.0;  ///< vertical stiffness of a planted leg [N/m]
  double foot_damping = 0.3;  ///< vertical damping of a planted leg [N s/m]
  double leg_rigidity = 500.0;  ///< stiffness holding a planted hip at its reach [N/m]
  double leg_rigidity_damping = 0.5;  ///< damping of that hold [N s/m]
  double foot_friction = 1.0;  ///< Coulomb mu of a planted foot
  FootSlip foot_slip = FootSlip::motor;  ///< how a slipping foot slides: motor (default) or coulomb
  double motor_gain = 1.0;  ///< leg motor velocity gain, at the hip [N s/m]
  double motor_torque_limit = 1.0e-3;  ///< leg motor torque limit [N m]
  // coordination (MODEL.md 3, docs/gait.md)
  bool leg_coordination = true;  ///< master switch of every coordination rule below
  bool rule_yield = true;  ///< Y: a leg in contact with a neighbour yields
  bool rule_early_liftoff = true;  ///< E: a stance leg lifts when its posterior neighbour swings close
  bool rule_wait = true;  ///< W: a stance leg at its rear limit waits for E (the tail does not)
  bool rule_pair = true;  ///< P: a leg at its rear limit lifts only with its partner
  bool rule_swing_stall = false;  ///< S: a swinging leg keeps its distance from the swinging leg ahead
  double sense_margin = 0.006;  ///< S (and the retrograde release) keep this beyond contact [m]
  double sense_fraction = 0.0;  ///< E fires this far (fraction) from side by side to contact (0: at 2 r + sense_margin)
  double wait_timeout = 1.0;  ///< longest wait at the rear limit [s]
  double pair_window = 0.6;  ///< P, in_phase: a swinging partner at most this far through its cycle counts [cycle]
  double antiphase_window = 0.05;  ///< P, antiphase: the partner at least 1/2 + this through its cycle [cycle]
  bool pair_lift = true;  ///< P, in_phase, slow gears: a leg lifting off takes its planted partner along
  Wave wave = Wave::direct;  ///< direction of the wave: direct (millipede) or retrograde (centipede)
  Pairing pairing = Pairing::in_phase;  ///< the two legs of a section: in_phase (millipede) or antiphase (centipede)
  RuleTiming rule_timing = RuleTiming::start;  ///< when the rules' events fall in a step: start (default) or midstep
  // turning (MODEL.md 4)
  double turn_speed = 3.0;  ///< the head's turning rate in swing [rad/s]
  double swing_heading_link =
      1.0;  ///< a swinging section's heading: this far from the anterior's heading (0) to its front link's (1)
  double head_turn_limit = 0.7853981633974483;  ///< the head's largest angle off its neck [rad] (45 degrees)
  bool turn_clearance = true;  ///< a swinging section turns only as far as its legs keep clear of their neighbours'
  // the fast gears' rules (MODEL.md 3, "Gears"): below gear_rules_from the rules' settings move
  // with the current duty toward these, reached at gear_rules_full
  double gear_rules_from = 0.75;  ///< nominal duty at and above which E, W and the headings are the rules as they are
  double gear_rules_full = 0.5;  ///< nominal duty at and below which they use the fast settings fully
  double fast_sense_fraction = 0.45;  ///< rule E's sense_fraction in the fast gears
  double fast_heading_link = 0.05;  ///< swing_heading_link in the fast gears
  double gear_shift_rate =
      0.17;  ///< a shift to a faster gear lowers the duty walked at most this fast [1/s] (0: at once)
  // perception and brain (MODEL.md 6-7)
  double antenna_length = 0.04;  ///< [m]
  double antenna_angle = 0.5235987755982988;  ///< each antenna's angle off the heading [rad] (30 degrees)
  double antenna_radius = 0.0003;  ///< [m]
  double smell_range = 0.3;  ///< [m]
  double eating_radius = 0.012;  ///< [m]
  double random_turn_max = 1.0471975511965976;  ///< largest random-walk turn [rad] (60 degrees)
  double random_turn_interval = 3.0;  ///< mean time between random-walk turns [s]
  double home_range = 0.5;  ///< the random walk turns home beyond this distance from home [m] (0: never)
  double turn_radius = 0.12;  ///< the tightest circle the body walks [m]: food inside it is approached wide (0: never)
  double turn_gear = 0.6;  ///< a turning head walks in this gear (nominal duty) or a faster one (0: its own gear)
  double turn_gear_angle = 0.2;  ///< ... while more than this much of its turn to the objective is left [rad]
  double avoid_turn = 1.0471975511965976;  ///< turn away from a touching antenna [rad] (60 degrees)
  double avoid_hold = 1.0;  ///< avoiding goes on this long after the last touch [s]
  bool follow_walls = false;  ///< avoid_obstacle follows the obstacle (thigmotaxis); false: the paper's turn-away rule
  double follow_fraction = 0.75;  ///< wall following keeps the wall-side contact this far along the antenna (fraction)
  double back_off_distance = 0.02;  ///< a contact this near along an antenna makes it back up [m]
  double back_off_time = 1.5;  ///< backing up goes on this long after such a contact [s]
  double stuck_time = 5.0;  ///< the brain checks its progress this often [s]
  double stuck_distance = 0.01;  ///< less progress than this in stuck_time: it backs up [m] (0: never)

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;

  /// Calls f(name, member pointer, docstring) for every field, in declaration order.
  template <class F>
  static void fields(F&& f) {
    using P = MillipedeParams;
    f("segments", &P::segments, "Number of sections (mass nodes) N, in [2, 1000000]. Default 20.");
    f("segment_length", &P::segment_length,
      "Rest length L of every link between neighbouring nodes [m], in (0, 10]. Default 0.01.");
    f("segment_mass", &P::segment_mass, "Mass m_i of every node [kg], in (0, 1000]. Default 0.002.");
    f("spring_stiffness", &P::spring_stiffness, "Spring stiffness k_s of every link [N/m], in [0, 1e9]. Default 40.");
    f("spring_damping", &P::spring_damping,
      "Damping k_d of every link, along the link [N s/m], in [0, 1e9]. Default 0.1.");
    f("body_width", &P::body_width,
      "Body width [m], in (0, 10]; each node touches the ground as a sphere of radius body_width/2, and the "
      "hips sit body_width/2 to each side. Default 0.008.");
    f("bending_stiffness", &P::bending_stiffness,
      "Stiffness of the body against bending at each interior node [N m], in [0, 1e6]: the energy "
      "bending_stiffness (1 - cos a) for an angle a between consecutive links, in every "
      "direction. The paper's chain has none (0); a real millipede's rings are stiff, and without "
      "it a body pushed by its legs buckles sideways. Taken explicitly: keep "
      "bending_stiffness / segment_length^2 well below spring_stiffness. Default 2e-3.");
    f("legs", &P::legs, "Whether every section carries a left and a right leg. Default True.");
    f("leg_length", &P::leg_length,
      "Length of a rigid leg, hip to foot [m], > standing_height; legs of neighbouring sections can "
      "touch when 2 leg_length sin(leg_swing_limit) > segment_length. In (0, 10]. Default 0.03.");
    f("standing_height", &P::standing_height,
      "Height of a node above the ground when its legs are planted [m], > 0 and < leg_length; it sets "
      "the leg's fixed elevation asin(standing_height / leg_length). Default 0.01.");
    f("leg_swing_limit", &P::leg_swing_limit,
      "Leg angle limit theta_max [rad], in (0, pi/2): a leg swings between -theta_max (rear) and "
      "+theta_max (front). Default radians(20).");
    f("push_speed", &P::push_speed,
      "Angular speed of a leg in stance, backward [rad/s], in (0, 1000]: the motor's target. With swing_speed "
      "it sets the duty factor ~ swing_speed / (push_speed + swing_speed). Default 1.0.");
    f("swing_speed", &P::swing_speed, "Angular speed of a leg in swing, forward [rad/s], in (0, 1000]. Default 3.0.");
    f("swing_lift", &P::swing_lift,
      "Height above the ground of a swinging foot [m], in [0, 10]: enough to clear the ground, not to "
      "pass over a neighbouring leg. Default 0.004.");
    f("leg_radius", &P::leg_radius,
      "Radius of the capsule of a leg for leg-leg contacts [m], in (0, 1]. Default 0.0005.");
    f("foot_stiffness", &P::foot_stiffness,
      "Vertical stiffness of a planted leg, foot contact and leg compliance together [N/m], in (0, 1e9]: a "
      "leg carrying one node's weight m g is compressed by m g / foot_stiffness, and a leg that "
      "touches down under a sagging section pushes it back up. Default 20.");
    f("foot_damping", &P::foot_damping, "Vertical damping of a planted leg [N s/m], in [0, 1e9]. Default 0.3.");
    f("leg_rigidity", &P::leg_rigidity,
      "Stiffness that holds a planted leg's hip at its horizontal reach from the foot (the rigid "
      "leg, as a stiff penalty) [N/m], in (0, 1e9]. Default 500.");
    f("leg_rigidity_damping", &P::leg_rigidity_damping,
      "Damping of that hold, along the reach [N s/m], in [0, 1e9]. Default 0.5.");
    f("foot_friction", &P::foot_friction,
      "Coulomb friction coefficient of a planted foot, in [0, 100]: the foot slips when the horizontal force "
      "it transmits exceeds foot_friction times its normal load. Default 1.0.");
    f("foot_slip", &P::foot_slip,
      "How a planted foot whose horizontal force leaves the friction cone (foot_friction times its "
      "normal load) slides (MODEL.md 3): 'motor' (default: the force is capped for the step and the "
      "foot then slides to where its leg has turned at push_speed, at reach r0) or 'coulomb' (the "
      "foot's force at the end of the step is held on the cone, found within the implicit step, and "
      "the foot slides along it as far as the force balance gives: an associated return mapping on "
      "the leg's compliance; a slide that reverses within the step ends it held; its walking speed "
      "converges in dt, docs/gait.md). 'coulomb' is a law of "
      "the native mechanics: WorldParams.backend 'bullet' refuses it. Default 'motor'.");
    f("motor_gain", &P::motor_gain,
      "Velocity gain of a leg motor, expressed at the hip [N s/m], in (0, 1e9]: the motor force is "
      "motor_gain (push_speed r - v_t), r the reach, v_t the hip's speed along the leg's sweep. "
      "Default 1.0.");
    f("motor_torque_limit", &P::motor_torque_limit,
      "Torque limit of a leg motor [N m], in (0, 1e6] (a force limit motor_torque_limit / r at the hip). "
      "Default 1e-3.");
    f("leg_coordination", &P::leg_coordination,
      "Master switch of the coordination rules (yield, early lift-off, wait, pair): False makes every "
      "leg cycle on its own and pass through its neighbours (contacts are still counted), for "
      "ablations. Default True.");
    f("rule_yield", &P::rule_yield,
      "Rule Y: legs may not collide; the anterior leg of a touching pair lifts off if in stance, "
      "else the posterior one stalls (wave='retrograde': the posterior leg touches down if it swings, "
      "else the anterior one lifts off). Default True.");
    f("rule_early_liftoff", &P::rule_early_liftoff,
      "Rule E: a stance leg lifts off when its posterior neighbour, swinging, comes within "
      "2 leg_radius + sense_margin (or as sense_fraction says); wave='retrograde': a swinging leg "
      "touches down where it is when the planted leg ahead comes that near. Default True.");
    f("rule_wait", &P::rule_wait,
      "Rule W: a stance leg that reaches its rear limit waits there for rule E (at most wait_timeout); "
      "the tail's legs, with no posterior neighbour, do not wait (wave='retrograde': it waits until the "
      "leg ahead swings and has swung clear, and the head's legs do not wait). Default True.");
    f("rule_pair", &P::rule_pair,
      "Rule P: a leg at its rear limit lifts off only when the other leg of its section is at its "
      "rear limit or in swing. Default True.");
    f("rule_swing_stall", &P::rule_swing_stall,
      "Rule S: a swinging leg does not close in on the swinging leg ahead of it nearer than "
      "2 leg_radius + sense_margin: it holds its angle in the air. Default False.");
    f("sense_margin", &P::sense_margin,
      "Margin of rule E beyond contact [m], in [0, 10]: it sets the phase lag between neighbours (a wider "
      "margin, a shorter lag) and the spacing of neighbouring swinging legs (a narrower one lets "
      "them touch); also rule S's distance and, retrograde, how far the leg ahead must have swung "
      "clear (its foot sense_margin farther than the hips are apart). Default 0.006.");
    f("sense_fraction", &P::sense_fraction,
      "Rule E's trigger, in [0, 1): 0 (default) fires E within the fixed 2 leg_radius + sense_margin; "
      "a fraction f > 0 fires it when the swinging posterior neighbour has closed f of the gap the "
      "pair would have side by side (the posterior leg at this leg's angle, with the hips where they "
      "are now: it follows the body's sag and bending) down to contact. In a gear faster than "
      "gear_rules_from E moves toward fast_sense_fraction with the duty. Default 0.");
    f("wait_timeout", &P::wait_timeout, "Longest wait of rule W [s], in (0, 1e6]. Default 1.0.");
    f("pair_window", &P::pair_window,
      "Rule P, in_phase, in (0, 1] [cycle]: a leg at its rear limit lifts off only if its partner is "
      "at its rear limit too or swinging and at most pair_window through its cycle (its progress read "
      "from its state and angle at the gear's speeds). 0.6 (default) takes any swing of a gear whose "
      "duty is 0.4 or more, as the rule always did. Default 0.6.");
    f("antiphase_window", &P::antiphase_window,
      "Rule P, antiphase, in (0, 0.5) [cycle]: a leg at its rear limit lifts off only if its partner is "
      "at least 1/2 + antiphase_window through its cycle (its progress read as for pair_window), so that "
      "each leg waits for the other and their offset settles at half a cycle; of two legs both waiting "
      "at their rear limits the one that has waited longer goes, the left one if equal. Default 0.05.");
    f("pair_lift", &P::pair_lift,
      "Rule P, in_phase with the direct wave, in the slow gears (a nominal duty at or above "
      "gear_rules_from): a leg that lifts off while its partner stays planted (mostly early, by rule E: "
      "its posterior neighbour closing in) takes the partner with it, unless the partner is at its "
      "front limit, so that the pair lifts in the same step. False: each leg lifts on its own side's "
      "rules, the partner at its rear limit or on its own E a few steps later; the pairs' lift-offs "
      "then settle with one side ~10 ms ahead, and the body walks up to ~1.3 degrees crabwise, 0.4-0.7 "
      "body widths off the head's path walking straight (MODEL.md 3). Default True.");
    f("wave", &P::wave,
      "Direction of the metachronal wave: 'direct' (tail to head, millipedes: the anterior leg of a "
      "touching pair yields by lifting, the tail's legs pace) or 'retrograde' (head to tail, "
      "centipedes: the posterior leg yields by touching down, the head's legs pace). Default 'direct'.");
    f("pairing", &P::pairing,
      "How the two legs of a section step (rule P): 'in_phase' (together, millipedes) or "
      "'antiphase' (half a cycle apart, centipedes). Default 'in_phase'.");
    f("rule_timing", &P::rule_timing,
      "When the coordination rules' events fall within the time step (MODEL.md 3): 'start' (default: "
      "every rule reads the state at the start of the step, so an event that falls between two steps "
      "waits for the next) or 'midstep' (a swinging leg that reaches its front limit within the first "
      "half of the step touches down in it, put at the limit; rule E also fires when the swinging leg, "
      "turned on by half a step at swing_speed, comes within the sense distance; a planted leg within "
      "half a step's swing of its front limit is not lifted to make way). The rules are the "
      "same as dt -> 0. With foot_slip 'coulomb' and implicit_bending, 'midstep' keeps the stride (body "
      "lengths a cycle) within 1% of its dt -> 0 value to dt = 13 ms but the speed within 2% only to "
      "4 ms; 'start' keeps both within 2% to 10 ms (docs/gait.md). Default 'start'.");
    f("turn_speed", &P::turn_speed,
      "Angular speed at which the head turns toward its objective while its legs swing [rad/s], "
      "in [0, 1000]. Default 3.0.");
    f("swing_heading_link", &P::swing_heading_link,
      "How a section whose two legs both swing turns (MODEL.md 4), in [0, 1]: it takes the heading "
      "this fraction of the way from the heading the section ahead has at the start of the stage (0) "
      "to the direction of its front link, toward the section ahead (1: aligned with the link). "
      "Below 1 a swinging section turns less with the body's lateral sway, which is what holds the "
      "fast gears; in a gear faster than gear_rules_from the link moves toward fast_heading_link with "
      "the duty (MODEL.md 3, the fast gears' rules). Default 1.0.");
    f("head_turn_limit", &P::head_turn_limit,
      "Largest angle between the head's heading and its neck (the link from section 1 to the head) "
      "[rad], in [0, pi] (0: no limit): the head does not turn farther off its body. "
      "Default radians(45).");
    f("gear_shift_rate", &P::gear_shift_rate,
      "How fast a shift to a faster gear goes [nominal duty per second], in [0, 1000]: after "
      "Millipede.set_gear (or BrainControl.set_gear) asks for a lower duty than the one walked, the "
      "duty walked falls toward it by at most gear_shift_rate dt a step (the leg speeds follow: "
      "Millipede.gear, gear_speeds); a shift to a slower gear is made at once. A wave of many legs "
      "reorganises into one of few over the shift instead of breaking (MODEL.md 3, Gears). 0: every "
      "shift at once. Default 0.17 (0.79 to 0.28 in 3 s; measured: docs/gait.md).");
    f("turn_clearance", &P::turn_clearance,
      "Whether a section whose two legs both swing turns only as far as its legs stay out of contact "
      "with the same side's legs of the sections ahead and behind (or no deeper into a contact they are "
      "in): its heading turn is cut back (bisection, 8 halvings) to the largest part that keeps them "
      "clear, so that neighbouring legs' axes never cross once the wave has formed (MODEL.md 4). A "
      "head bent off its body turns only as far as its legs allow, which slows a turn (the brain "
      "turns in turn_gear). False: the swinging sections take their headings whatever their legs "
      "touch. Default True.");
    f("gear_rules_from", &P::gear_rules_from,
      "The nominal duty factor (the current gear: Millipede.set_gear) at and above which rule E, rule "
      "W and the swinging sections' headings are the rules as they are, in [0.2, 0.85]; in faster "
      "gears (a lower duty) they move linearly with the duty toward the fast gears' rules, reached at "
      "gear_rules_full: E's trigger distance is blended between its own and fast_sense_fraction's, "
      "the heading link between swing_heading_link and fast_heading_link, and the clearance the "
      "retrograde W asks of the leg ahead shrinks to none (MODEL.md 3, Gears). No clock: the duty is "
      "the gear's, read at each step. Default 0.75 (the default creature's own gear, so that its "
      "default walk is the rules' own).");
    f("gear_rules_full", &P::gear_rules_full,
      "The nominal duty factor at and below which the fast gears' rules hold fully (E at "
      "fast_sense_fraction, the headings at fast_heading_link, the retrograde W asking no clearance), in "
      "[0.2, gear_rules_from]. Default 0.5.");
    f("fast_sense_fraction", &P::fast_sense_fraction,
      "Rule E's sense_fraction in the fast gears (at and below gear_rules_full), in [0, 1): E fires "
      "when the swinging posterior neighbour has closed this fraction of the side-by-side gap (as "
      "sense_fraction; 0: within the fixed 2 leg_radius + sense_margin). Set it and fast_heading_link "
      "to sense_fraction and swing_heading_link to keep E and the headings the same in every gear. "
      "Default 0.45 (docs/gait.md, the gears).");
    f("fast_heading_link", &P::fast_heading_link,
      "swing_heading_link in the fast gears (at and below gear_rules_full), in [0, 1]: a swinging "
      "section turns only this far from the heading of the section ahead toward its front link, "
      "which keeps the body from swaying when most legs are up. Default 0.05 (docs/gait.md, the "
      "gears).");
    f("antenna_length", &P::antenna_length,
      "Length of each antenna, from the head forward-left and forward-right [m], in (0, 10]. Default 0.04.");
    f("antenna_angle", &P::antenna_angle,
      "Angle of each antenna off the head's heading [rad], in [0, pi/2]. Default radians(30).");
    f("antenna_radius", &P::antenna_radius, "Radius of the thin antenna capsules [m], in (0, 1]. Default 0.0003.");
    f("smell_range", &P::smell_range, "Distance within which food is smelled [m], in [0, 10000]. Default 0.3.");
    f("eating_radius", &P::eating_radius,
      "Food within this distance of the head (in the ground plane) is eaten [m], in (0, 100]. Default 0.012.");
    f("random_turn_max", &P::random_turn_max,
      "Largest objective turn of the random walk [rad], in [0, pi] (turns uniform in +-this). Default radians(60).");
    f("random_turn_interval", &P::random_turn_interval,
      "Mean time between random-walk turns [s], in (0, 1e6] (exponentially distributed). Default 3.0.");
    f("home_range", &P::home_range,
      "The random walk's home range [m], in [0, 10000]: at a random-walk turn farther than this from home "
      "(where the millipede was placed, then where it last ate; the path integrator's vector, "
      "Perception.home_distance), the turn is toward home plus a random part in +-random_turn_max/2, "
      "so that a millipede that smells nothing keeps searching around home instead of drifting "
      "off. 0: a plain random walk. Default 0.5.");
    f("turn_radius", &P::turn_radius,
      "The radius of the tightest circle the body walks [m], in [0, 100]: track_food turns toward food "
      "only when it lies outside the circle of this radius tangent to the heading on the food's side "
      "(distance >= 2 turn_radius |sin(bearing)|); food inside it, which a turn toward it would only "
      "circle, it approaches wide: straight on until the food is outside (docs/MODEL.md 7). 0: always "
      "toward the food. Default 0.12 (measured: docs/MODEL.md 4).");
    f("turn_gear", &P::turn_gear,
      "The gear a turning head walks in (a nominal duty factor, as Millipede.set_gear takes), 0 (off) "
      "or in [0.2, 0.85]: while the head has more than turn_gear_angle left to turn to its objective "
      "(the brain's or set_objective_turn's), the legs walk in this gear, or in the creature's own "
      "gear if that is faster (a lower duty); then in its own gear again (Millipede.gear, which "
      "set_gear sets, is not changed). Read from the state at each step: no clock. A faster gear "
      "swings the head's legs more often, and the head turns only while both its legs swing, so it "
      "turns sooner (a head bent as far as turn_clearance lets its legs go is the slow part of a "
      "turn). 0: every turn in the creature's own gear. Default 0.6 (measured: docs/MODEL.md 4).");
    f("turn_gear_angle", &P::turn_gear_angle,
      "How much of the head's turn to its objective must be left for the legs to walk in turn_gear "
      "[rad], "
      "in [0, pi]. Default 0.2.");
    f("avoid_turn", &P::avoid_turn,
      "Objective turn away from the side whose antenna touches [rad], in (0, pi]. Default radians(60).");
    f("avoid_hold", &P::avoid_hold,
      "How long an encounter with an obstacle (avoid_obstacle in control) goes on after the antennas "
      "last touched [s], in [0, 1e6]; it ends sooner when both antennas are free and the food is smelled "
      "on the side away from the obstacle, never while an antenna touches. Default 1.0.");
    f("follow_walls", &P::follow_walls,
      "avoid_obstacle's response: False (default), the paper's rule: while an antenna touches, the "
      "objective is avoid_turn away from its side (turn to the other side), and straight on once both "
      "are free; True: it follows the obstacle (thigmotaxis): it keeps the contact of the antenna on "
      "the obstacle's side at follow_fraction of its length (docs/MODEL.md 7; both measured in "
      "docs/benchmarks.md). Default False.");
    f("follow_fraction", &P::follow_fraction,
      "Wall following (avoid_obstacle): the millipede steers to keep the contact of the antenna on "
      "the obstacle's side at this fraction of the antenna's length, turning away when it is "
      "nearer and toward the obstacle when it is farther or lost, in (0, 1]. Default 0.75.");
    f("back_off_distance", &P::back_off_distance,
      "avoid_obstacle backs up (walks backward, turning away) when an antenna touches within this "
      "distance along it [m], in [0, 10] (0: never). Default 0.02.");
    f("back_off_time", &P::back_off_time,
      "How long backing up goes on after the last contact within back_off_distance [s], in [0, 1e6]. "
      "Default 1.5.");
    f("stuck_time", &P::stuck_time,
      "The brain compares where the head is with where it was stuck_time ago [s], in (0, 1e6]. Default 5.0.");
    f("stuck_distance", &P::stuck_distance,
      "If the head has moved less than this in stuck_time [m], in [0, 100], the millipede is stuck (legs "
      "pressed together, the body wedged or wrapped round an obstacle): avoid_obstacle takes "
      "control and backs up for back_off_time, turning to a side drawn from the world's stream. "
      "0: never. Default 0.01.");
  }
};

/// Parameters of a world: time step, integrator, gravity, ground. Units SI, z is up.
struct WorldParams {
  /// Physics time step [s], > 0. Default 2e-3 (the gait's figures are unchanged from
  /// 0.25 ms to 4 ms, docs/gait.md; the explicit integrator needs dt below ~0.86 sqrt(m/k)).
  double dt = 2e-3;
  /// Body integrator. Default Integrator::implicit.
  Integrator integrator = Integrator::implicit;
  /// Whether `implicit` takes the bending force into its solve (its Jacobian: a block
  /// pentadiagonal system, O(N)): stable at any dt, but ~1.3 us more a step at 20
  /// segments; false: bending explicit, stable below ~5 ms at the defaults (MODEL.md 1b).
  /// bdf2 always takes it; implicit_scalar and explicit never. Default false.
  bool implicit_bending = false;
  /// Mechanics backend (native or bullet, where built). Default Backend::native.
  Backend backend = Backend::native;
  /// Gravitational acceleration along -z [m/s^2], >= 0. Default 9.81.
  double gravity = 9.81;
  /// Seed of the world's random stream (random leg starts, random walk). Default 0.
  std::uint64_t seed = 0;
  /// Whether the ground plane z = ground_height exists. Default true.
  bool ground = true;
  /// Height of the ground plane [m]. Default 0.
  double ground_height = 0.0;
  /// Penalty stiffness of a node's ground contact [N/m], > 0. Default 2000
  /// (a resting 2 g node sinks 0.01 mm).
  double ground_stiffness = 2000.0;
  /// Damping of a node's ground contact, along the normal [N s/m], >= 0. Default 1.0.
  double ground_damping = 1.0;
  /// Coulomb friction coefficient mu between nodes and ground, >= 0. Default 0.8.
  double ground_friction = 0.8;
  /// Slip speed below which Coulomb friction is regularised to viscous [m/s], > 0; a
  /// tangential force F below mu N makes a node creep at v_slip F / (mu N). Default 1e-5.
  double friction_slip_speed = 1e-5;
  /// A node faster than this is taken as a diverging run [m/s], > 0. Default 1000.
  double max_speed = 1000.0;
  /// Period of perception and the brain [s], > 0 (rounded to whole steps, at least one).
  /// Default 0.02.
  double control_period = 0.02;

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;

  /// Calls f(name, member pointer, docstring) for every field, in declaration order.
  template <class F>
  static void fields(F&& f) {
    f("dt", &WorldParams::dt,
      "Physics time step [s], in [1e-9, 10]. Default 2e-3 (the gait's figures are unchanged from 0.25 ms to "
      "4 ms, docs/gait.md; the explicit integrator needs dt below ~0.86 sqrt(m/k)).");
    f("integrator", &WorldParams::integrator,
      "Body integrator: 'implicit' (linearised backward Euler, full spring Jacobian, O(N) block solve; the "
      "bending's Jacobian too with implicit_bending), 'bdf2' (linearised second-order BDF, spring and bending "
      "Jacobians, O(N) block solve; it keeps the last step's increments, part of the state), "
      "'implicit_scalar' (the paper's scheme, O(N) Thomas solve) or 'explicit' (symplectic Euler, the paper's "
      "eqs. 6-7). Default 'implicit'.");
    f("implicit_bending", &WorldParams::implicit_bending,
      "Whether 'implicit' takes the bending force into its solve (its Gauss-Newton Jacobian: a block "
      "pentadiagonal system, still O(N)): stable at any dt (the gait holds at 8 ms), but about 1.3 us more a "
      "step at 20 segments; False: the bending force is explicit, stable while dt is below ~5 ms at the "
      "defaults (docs/MODEL.md 1b). 'bdf2' always takes it into its solve; 'implicit_scalar' and 'explicit' "
      "never. Default False.");
    f("backend", &WorldParams::backend,
      "Mechanics backend: 'native' (the library's own dynamics, with `integrator`) or 'bullet' "
      "(Bullet Physics, in builds that have it: millipede.backends(); the integrator is then "
      "Bullet's). Default 'native'.");
    f("gravity", &WorldParams::gravity, "Gravitational acceleration along -z [m/s^2], in [0, 1000]. Default 9.81.");
    f("seed", &WorldParams::seed, "Seed of the world's random stream. Default 0.");
    f("ground", &WorldParams::ground, "Whether the ground plane z = ground_height exists. Default True.");
    f("ground_height", &WorldParams::ground_height, "Height of the ground plane [m]. In [-1e6, 1e6]. Default 0.");
    f("ground_stiffness", &WorldParams::ground_stiffness,
      "Penalty stiffness of a node's ground contact [N/m], in (0, 1e12]. Default 2000.");
    f("ground_damping", &WorldParams::ground_damping,
      "Damping of a node's ground contact along the normal [N s/m], in [0, 1e9]. Default 1.0.");
    f("ground_friction", &WorldParams::ground_friction,
      "Coulomb friction coefficient mu between nodes and ground, in [0, 100]. Default 0.8.");
    f("friction_slip_speed", &WorldParams::friction_slip_speed,
      "Slip speed below which Coulomb friction is regularised to viscous [m/s], in (0, 1000]; a force below mu N makes "
      "a node creep at v_slip F / (mu N). Default 1e-5.");
    f("max_speed", &WorldParams::max_speed,
      "A node faster than this is taken as a diverging run [m/s], in (0, 1e8]. Default 1000.");
    f("control_period", &WorldParams::control_period,
      "Period of perception and the brain [s], in (0, 1e6], rounded to whole steps (at least one): they tick "
      "slower than the physics. Default 0.02.");
  }
};

}  // namespace millipede
