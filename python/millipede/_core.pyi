"""Type stubs of millipede._core, the compiled core (re-exported by the package)."""

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

__version__: str

IntegratorName = Literal["implicit", "implicit_scalar", "explicit", "bdf2"]
BackendName = Literal["native", "bullet"]

class WorldInUseError(RuntimeError):
    """A world was used while it is being stepped (from a second thread, or from inside its own
    step); the refused call changed nothing."""

class SimulationError(RuntimeError):
    """A step produced a non-finite or runaway state; the world keeps its last finite state."""

    time: float
    """Simulated time [s] of the last good state."""
    millipede: int
    """Index of the millipede that diverged."""
    node: int
    """Index of the first node found diverged, -1 if none in particular."""

class BatchError(RuntimeError):
    """Some worlds of a step_all batch failed; every other world ran its time."""

    errors: list[tuple[int, BaseException]]
    """(index in the batch, the exception that world raised), in batch order; __cause__ is the first."""

class MillipedeParams:
    """Parameters of one millipede: body, legs, gait. Units SI; index 0 is the head."""

    segments: int
    """Number of sections (mass nodes) N, in [2, 1000000]. Default 20."""
    segment_length: float
    """Rest length L of every link between neighbouring nodes [m], in (0, 10]. Default 0.01."""
    segment_mass: float
    """Mass m_i of every node [kg], in (0, 1000]. Default 0.002."""
    spring_stiffness: float
    """Spring stiffness k_s of every link [N/m], in [0, 1e9]. Default 40."""
    spring_damping: float
    """Damping k_d of every link, along the link [N s/m], in [0, 1e9]. Default 0.1."""
    body_width: float
    """Body width [m], in (0, 10]; each node touches the ground as a sphere of radius body_width/2, and the hips sit body_width/2 to each side. Default 0.008."""
    bending_stiffness: float
    """Stiffness of the body against bending at each interior node [N m], in [0, 1e6]: the energy bending_stiffness (1 - cos a) for an angle a between consecutive links, in every direction. The paper's chain has none (0); a real millipede's rings are stiff, and without it a body pushed by its legs buckles sideways. Taken explicitly: keep bending_stiffness / segment_length^2 well below spring_stiffness. Default 2e-3."""
    legs: bool
    """Whether every section carries a left and a right leg. Default True."""
    leg_length: float
    """Length of a rigid leg, hip to foot [m], > standing_height; legs of neighbouring sections can touch when 2 leg_length sin(leg_swing_limit) > segment_length. In (0, 10]. Default 0.03."""
    standing_height: float
    """Height of a node above the ground when its legs are planted [m], > 0 and < leg_length; it sets the leg's fixed elevation asin(standing_height / leg_length). Default 0.01."""
    leg_swing_limit: float
    """Leg angle limit theta_max [rad], in (0, pi/2): a leg swings between -theta_max (rear) and +theta_max (front). Default radians(20)."""
    push_speed: float
    """Angular speed of a leg in stance, backward [rad/s], in (0, 1000]: the motor's target. With swing_speed it sets the duty factor ~ swing_speed / (push_speed + swing_speed). Default 1.0."""
    swing_speed: float
    """Angular speed of a leg in swing, forward [rad/s], in (0, 1000]. Default 3.0."""
    swing_lift: float
    """Height above the ground of a swinging foot [m], in [0, 10]: enough to clear the ground, not to pass over a neighbouring leg. Default 0.004."""
    leg_radius: float
    """Radius of the capsule of a leg for leg-leg contacts [m], in (0, 1]. Default 0.0005."""
    foot_stiffness: float
    """Vertical stiffness of a planted leg, foot contact and leg compliance together [N/m], in (0, 1e9]: a leg carrying one node's weight m g is compressed by m g / foot_stiffness, and a leg that touches down under a sagging section pushes it back up. Default 20."""
    foot_damping: float
    """Vertical damping of a planted leg [N s/m], in [0, 1e9]. Default 0.3."""
    leg_rigidity: float
    """Stiffness that holds a planted leg's hip at its horizontal reach from the foot (the rigid leg, as a stiff penalty) [N/m], in (0, 1e9]. Default 500."""
    leg_rigidity_damping: float
    """Damping of that hold, along the reach [N s/m], in [0, 1e9]. Default 0.5."""
    foot_friction: float
    """Coulomb friction coefficient of a planted foot, in [0, 100]: the foot slips when the horizontal force it transmits exceeds foot_friction times its normal load. Default 1.0."""
    foot_slip: str
    """How a planted foot whose horizontal force leaves the friction cone (foot_friction times its normal load) slides (MODEL.md 3): 'motor' (default: the force is capped for the step and the foot then slides to where its leg has turned at push_speed, at reach r0) or 'coulomb' (the foot's force at the end of the step is held on the cone, found within the implicit step, and the foot slides along it as far as the force balance gives: an associated return mapping on the leg's compliance; a slide that reverses within the step ends it held; its walking speed converges in dt, docs/gait.md). 'coulomb' is a law of the native mechanics: WorldParams.backend 'bullet' refuses it. Default 'motor'."""
    motor_gain: float
    """Velocity gain of a leg motor, expressed at the hip [N s/m], in (0, 1e9]: the motor force is motor_gain (push_speed r - v_t), r the reach, v_t the hip's speed along the leg's sweep. Default 1.0."""
    motor_torque_limit: float
    """Torque limit of a leg motor [N m], in (0, 1e6] (a force limit motor_torque_limit / r at the hip). Default 1e-3."""
    leg_coordination: bool
    """Master switch of the coordination rules (yield, early lift-off, wait, pair): False makes every leg cycle on its own and pass through its neighbours (contacts are still counted), for ablations. Default True."""
    rule_yield: bool
    """Rule Y: legs may not collide; the anterior leg of a touching pair lifts off if in stance, else the posterior one stalls (wave='retrograde': the posterior leg touches down if it swings, else the anterior one lifts off). Default True."""
    rule_early_liftoff: bool
    """Rule E: a stance leg lifts off when its posterior neighbour, swinging, comes within 2 leg_radius + sense_margin (or as sense_fraction says); wave='retrograde': a swinging leg touches down where it is when the planted leg ahead comes that near. Default True."""
    rule_wait: bool
    """Rule W: a stance leg that reaches its rear limit waits there for rule E (at most wait_timeout); the tail's legs, with no posterior neighbour, do not wait (wave='retrograde': it waits until the leg ahead swings and has swung clear, and the head's legs do not wait). Default True."""
    rule_pair: bool
    """Rule P: a leg at its rear limit lifts off only when the other leg of its section is at its rear limit or in swing. Default True."""
    rule_swing_stall: bool
    """Rule S: a swinging leg does not close in on the swinging leg ahead of it nearer than 2 leg_radius + sense_margin: it holds its angle in the air. Default False."""
    sense_margin: float
    """Margin of rule E beyond contact [m], in [0, 10]: it sets the phase lag between neighbours (a wider margin, a shorter lag) and the spacing of neighbouring swinging legs (a narrower one lets them touch); also rule S's distance and, retrograde, how far the leg ahead must have swung clear (its foot sense_margin farther than the hips are apart). Default 0.006."""
    sense_fraction: float
    """Rule E's trigger, in [0, 1): 0 (default) fires E within the fixed 2 leg_radius + sense_margin; a fraction f > 0 fires it when the swinging posterior neighbour has closed f of the gap the pair would have side by side (the posterior leg at this leg's angle, with the hips where they are now: it follows the body's sag and bending) down to contact. In a gear faster than gear_rules_from E moves toward fast_sense_fraction with the duty. Default 0."""
    wait_timeout: float
    """Longest wait of rule W [s], in (0, 1e6]. Default 1.0."""
    pair_window: float
    """Rule P, in_phase, in (0, 1] [cycle]: a leg at its rear limit lifts off only if its partner is at its rear limit too or swinging and at most pair_window through its cycle (its progress read from its state and angle at the gear's speeds). 0.6 (default) takes any swing of a gear whose duty is 0.4 or more, as the rule always did. Default 0.6."""
    antiphase_window: float
    """Rule P, antiphase, in (0, 0.5) [cycle]: a leg at its rear limit lifts off only if its partner is at least 1/2 + antiphase_window through its cycle (its progress read as for pair_window), so that each leg waits for the other and their offset settles at half a cycle; of two legs both waiting at their rear limits the one that has waited longer goes, the left one if equal. Default 0.05."""
    pair_lift: bool
    """Rule P, in_phase with the direct wave, in the slow gears (a nominal duty at or above gear_rules_from): a leg that lifts off while its partner stays planted (mostly early, by rule E: its posterior neighbour closing in) takes the partner with it, unless the partner is at its front limit, so that the pair lifts in the same step. False: each leg lifts on its own side's rules, the partner at its rear limit or on its own E a few steps later; the pairs' lift-offs then settle with one side ~10 ms ahead, and the body walks up to ~1.3 degrees crabwise, 0.4-0.7 body widths off the head's path walking straight (MODEL.md 3). Default True."""
    wave: str
    """Direction of the metachronal wave: 'direct' (tail to head, millipedes: the anterior leg of a touching pair yields by lifting, the tail's legs pace) or 'retrograde' (head to tail, centipedes: the posterior leg yields by touching down, the head's legs pace). Default 'direct'."""
    pairing: str
    """How the two legs of a section step (rule P): 'in_phase' (together, millipedes) or 'antiphase' (half a cycle apart, centipedes). Default 'in_phase'."""
    rule_timing: str
    """When the coordination rules' events fall within the time step (MODEL.md 3): 'start' (default: every rule reads the state at the start of the step, so an event that falls between two steps waits for the next) or 'midstep' (a swinging leg that reaches its front limit within the first half of the step touches down in it, put at the limit; rule E also fires when the swinging leg, turned on by half a step at swing_speed, comes within the sense distance; a planted leg within half a step's swing of its front limit is not lifted to make way). The rules are the same as dt -> 0. With foot_slip 'coulomb' and implicit_bending, 'midstep' keeps the stride (body lengths a cycle) within 1% of its dt -> 0 value to dt = 13 ms but the speed within 2% only to 4 ms; 'start' keeps both within 2% to 10 ms (docs/gait.md). Default 'start'."""
    turn_speed: float
    """Angular speed at which the head turns toward its objective while its legs swing [rad/s], in [0, 1000]. Default 3.0."""
    swing_heading_link: float
    """How a section whose two legs both swing turns (MODEL.md 4), in [0, 1]: it takes the heading this fraction of the way from the heading the section ahead has at the start of the stage (0) to the direction of its front link, toward the section ahead (1: aligned with the link). Below 1 a swinging section turns less with the body's lateral sway, which is what holds the fast gears; in a gear faster than gear_rules_from the link moves toward fast_heading_link with the duty (MODEL.md 3, the fast gears' rules). Default 1.0."""
    head_turn_limit: float
    """Largest angle between the head's heading and its neck (the link from section 1 to the head) [rad], in [0, pi] (0: no limit): the head does not turn farther off its body. Default radians(45)."""
    gear_shift_rate: float
    """How fast a shift to a faster gear goes [nominal duty per second], in [0, 1000]: after Millipede.set_gear (or BrainControl.set_gear) asks for a lower duty than the one walked, the duty walked falls toward it by at most gear_shift_rate dt a step (the leg speeds follow: Millipede.gear, gear_speeds); a shift to a slower gear is made at once. A wave of many legs reorganises into one of few over the shift instead of breaking (MODEL.md 3, Gears). 0: every shift at once. Default 0.17 (0.79 to 0.28 in 3 s; measured: docs/gait.md)."""
    turn_clearance: bool
    """Whether a section whose two legs both swing turns only as far as its legs stay out of contact with the same side's legs of the sections ahead and behind (or no deeper into a contact they are in): its heading turn is cut back (bisection, 8 halvings) to the largest part that keeps them clear, so that neighbouring legs' axes never cross once the wave has formed (MODEL.md 4). A head bent off its body turns only as far as its legs allow, which slows a turn (the brain turns in turn_gear). False: the swinging sections take their headings whatever their legs touch. Default True."""
    gear_rules_from: float
    """The nominal duty factor (the current gear: Millipede.set_gear) at and above which rule E, rule W and the swinging sections' headings are the rules as they are, in [0.2, 0.85]; in faster gears (a lower duty) they move linearly with the duty toward the fast gears' rules, reached at gear_rules_full: E's trigger distance is blended between its own and fast_sense_fraction's, the heading link between swing_heading_link and fast_heading_link, and the clearance the retrograde W asks of the leg ahead shrinks to none (MODEL.md 3, Gears). No clock: the duty is the gear's, read at each step. Default 0.75 (the default creature's own gear, so that its default walk is the rules' own)."""
    gear_rules_full: float
    """The nominal duty factor at and below which the fast gears' rules hold fully (E at fast_sense_fraction, the headings at fast_heading_link, the retrograde W asking no clearance), in [0.2, gear_rules_from]. Default 0.5."""
    fast_sense_fraction: float
    """Rule E's sense_fraction in the fast gears (at and below gear_rules_full), in [0, 1): E fires when the swinging posterior neighbour has closed this fraction of the side-by-side gap (as sense_fraction; 0: within the fixed 2 leg_radius + sense_margin). Set it and fast_heading_link to sense_fraction and swing_heading_link to keep E and the headings the same in every gear. Default 0.45 (docs/gait.md, the gears)."""
    fast_heading_link: float
    """swing_heading_link in the fast gears (at and below gear_rules_full), in [0, 1]: a swinging section turns only this far from the heading of the section ahead toward its front link, which keeps the body from swaying when most legs are up. Default 0.05 (docs/gait.md, the gears)."""
    antenna_length: float
    """Length of each antenna, from the head forward-left and forward-right [m], in (0, 10]. Default 0.04."""
    antenna_angle: float
    """Angle of each antenna off the head's heading [rad], in [0, pi/2]. Default radians(30)."""
    antenna_radius: float
    """Radius of the thin antenna capsules [m], in (0, 1]. Default 0.0003."""
    smell_range: float
    """Distance within which food is smelled [m], in [0, 10000]. Default 0.3."""
    eating_radius: float
    """Food within this distance of the head (in the ground plane) is eaten [m], in (0, 100]. Default 0.012."""
    random_turn_max: float
    """Largest objective turn of the random walk [rad], in [0, pi] (turns uniform in +-this). Default radians(60)."""
    random_turn_interval: float
    """Mean time between random-walk turns [s], in (0, 1e6] (exponentially distributed). Default 3.0."""
    home_range: float
    """The random walk's home range [m], in [0, 10000]: at a random-walk turn farther than this from home (where the millipede was placed, then where it last ate; the path integrator's vector, Perception.home_distance), the turn is toward home plus a random part in +-random_turn_max/2, so that a millipede that smells nothing keeps searching around home instead of drifting off. 0: a plain random walk. Default 0.5."""
    turn_radius: float
    """The radius of the tightest circle the body walks [m], in [0, 100]: track_food turns toward food only when it lies outside the circle of this radius tangent to the heading on the food's side (distance >= 2 turn_radius |sin(bearing)|); food inside it, which a turn toward it would only circle, it approaches wide: straight on until the food is outside (docs/MODEL.md 7). 0: always toward the food. Default 0.12 (measured: docs/MODEL.md 4)."""
    turn_gear: float
    """The gear a turning head walks in (a nominal duty factor, as Millipede.set_gear takes), 0 (off) or in [0.2, 0.85]: while the head has more than turn_gear_angle left to turn to its objective (the brain's or set_objective_turn's), the legs walk in this gear, or in the creature's own gear if that is faster (a lower duty); then in its own gear again (Millipede.gear, which set_gear sets, is not changed). Read from the state at each step: no clock. A faster gear swings the head's legs more often, and the head turns only while both its legs swing, so it turns sooner (a head bent as far as turn_clearance lets its legs go is the slow part of a turn). 0: every turn in the creature's own gear. Default 0.6 (measured: docs/MODEL.md 4)."""
    turn_gear_angle: float
    """How much of the head's turn to its objective must be left for the legs to walk in turn_gear [rad], in [0, pi]. Default 0.2."""
    avoid_turn: float
    """Objective turn away from the side whose antenna touches [rad], in (0, pi]. Default radians(60)."""
    avoid_hold: float
    """How long an encounter with an obstacle (avoid_obstacle in control) goes on after the antennas last touched [s], in [0, 1e6]; it ends sooner when both antennas are free and the food is smelled on the side away from the obstacle, never while an antenna touches. Default 1.0."""
    follow_walls: bool
    """avoid_obstacle's response: False (default), the paper's rule: while an antenna touches, the objective is avoid_turn away from its side (turn to the other side), and straight on once both are free; True: it follows the obstacle (thigmotaxis): it keeps the contact of the antenna on the obstacle's side at follow_fraction of its length (docs/MODEL.md 7; both measured in docs/benchmarks.md). Default False."""
    follow_fraction: float
    """Wall following (avoid_obstacle): the millipede steers to keep the contact of the antenna on the obstacle's side at this fraction of the antenna's length, turning away when it is nearer and toward the obstacle when it is farther or lost, in (0, 1]. Default 0.75."""
    back_off_distance: float
    """avoid_obstacle backs up (walks backward, turning away) when an antenna touches within this distance along it [m], in [0, 10] (0: never). Default 0.02."""
    back_off_time: float
    """How long backing up goes on after the last contact within back_off_distance [s], in [0, 1e6]. Default 1.5."""
    stuck_time: float
    """The brain compares where the head is with where it was stuck_time ago [s], in (0, 1e6]. Default 5.0."""
    stuck_distance: float
    """If the head has moved less than this in stuck_time [m], in [0, 100], the millipede is stuck (legs pressed together, the body wedged or wrapped round an obstacle): avoid_obstacle takes control and backs up for back_off_time, turning to a side drawn from the world's stream. 0: never. Default 0.01."""

    def __init__(
        self,
        *,
        segments: int = 20,
        segment_length: float = 0.01,
        segment_mass: float = 0.002,
        spring_stiffness: float = 40.0,
        spring_damping: float = 0.1,
        body_width: float = 0.008,
        bending_stiffness: float = 0.002,
        legs: bool = True,
        leg_length: float = 0.03,
        standing_height: float = 0.01,
        leg_swing_limit: float = 0.3490658503988659,
        push_speed: float = 1.0,
        swing_speed: float = 3.0,
        swing_lift: float = 0.004,
        leg_radius: float = 0.0005,
        foot_stiffness: float = 20.0,
        foot_damping: float = 0.3,
        leg_rigidity: float = 500.0,
        leg_rigidity_damping: float = 0.5,
        foot_friction: float = 1.0,
        foot_slip: str = "motor",
        motor_gain: float = 1.0,
        motor_torque_limit: float = 0.001,
        leg_coordination: bool = True,
        rule_yield: bool = True,
        rule_early_liftoff: bool = True,
        rule_wait: bool = True,
        rule_pair: bool = True,
        rule_swing_stall: bool = False,
        sense_margin: float = 0.006,
        sense_fraction: float = 0.0,
        wait_timeout: float = 1.0,
        pair_window: float = 0.6,
        antiphase_window: float = 0.05,
        pair_lift: bool = True,
        wave: str = "direct",
        pairing: str = "in_phase",
        rule_timing: str = "start",
        turn_speed: float = 3.0,
        swing_heading_link: float = 1.0,
        head_turn_limit: float = 0.7853981633974483,
        gear_shift_rate: float = 0.17,
        turn_clearance: bool = True,
        gear_rules_from: float = 0.75,
        gear_rules_full: float = 0.5,
        fast_sense_fraction: float = 0.45,
        fast_heading_link: float = 0.05,
        antenna_length: float = 0.04,
        antenna_angle: float = 0.5235987755982988,
        antenna_radius: float = 0.0003,
        smell_range: float = 0.3,
        eating_radius: float = 0.012,
        random_turn_max: float = 1.0471975511965976,
        random_turn_interval: float = 3.0,
        home_range: float = 0.5,
        turn_radius: float = 0.12,
        turn_gear: float = 0.6,
        turn_gear_angle: float = 0.2,
        avoid_turn: float = 1.0471975511965976,
        avoid_hold: float = 1.0,
        follow_walls: bool = False,
        follow_fraction: float = 0.75,
        back_off_distance: float = 0.02,
        back_off_time: float = 1.5,
        stuck_time: float = 5.0,
        stuck_distance: float = 0.01,
    ) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def replace(self, **changes: Any) -> MillipedeParams: ...
    @staticmethod
    def fields() -> list[tuple[str, str]]: ...

class WorldParams:
    """Parameters of a world: time step, integrator, gravity and ground. Units SI, z up."""

    dt: float
    """Physics time step [s], in [1e-9, 10]. Default 2e-3 (the gait's figures are unchanged from 0.25 ms to 4 ms, docs/gait.md; the explicit integrator needs dt below ~0.86 sqrt(m/k))."""
    integrator: IntegratorName
    """Body integrator: 'implicit' (linearised backward Euler, full spring Jacobian, O(N) block solve; the bending's Jacobian too with implicit_bending), 'bdf2' (linearised second-order BDF, spring and bending Jacobians, O(N) block solve; it keeps the last step's increments, part of the state), 'implicit_scalar' (the paper's scheme, O(N) Thomas solve) or 'explicit' (symplectic Euler, the paper's eqs. 6-7). Default 'implicit'."""
    implicit_bending: bool
    """Whether 'implicit' takes the bending force into its solve (its Gauss-Newton Jacobian: a block pentadiagonal system, still O(N)): stable at any dt (the gait holds at 8 ms), but about 1.3 us more a step at 20 segments; False: the bending force is explicit, stable while dt is below ~5 ms at the defaults (docs/MODEL.md 1b). 'bdf2' always takes it into its solve; 'implicit_scalar' and 'explicit' never. Default False."""
    backend: BackendName
    """Mechanics backend: 'native' (the library's own dynamics, with `integrator`) or 'bullet' (Bullet Physics, in builds that have it: millipede.backends(); the integrator is then Bullet's). Default 'native'."""
    gravity: float
    """Gravitational acceleration along -z [m/s^2], in [0, 1000]. Default 9.81."""
    seed: int
    """Seed of the world's random stream. Default 0."""
    ground: bool
    """Whether the ground plane z = ground_height exists. Default True."""
    ground_height: float
    """Height of the ground plane [m]. In [-1e6, 1e6]. Default 0."""
    ground_stiffness: float
    """Penalty stiffness of a node's ground contact [N/m], in (0, 1e12]. Default 2000."""
    ground_damping: float
    """Damping of a node's ground contact along the normal [N s/m], in [0, 1e9]. Default 1.0."""
    ground_friction: float
    """Coulomb friction coefficient mu between nodes and ground, in [0, 100]. Default 0.8."""
    friction_slip_speed: float
    """Slip speed below which Coulomb friction is regularised to viscous [m/s], in (0, 1000]; a force below mu N makes a node creep at v_slip F / (mu N). Default 1e-5."""
    max_speed: float
    """A node faster than this is taken as a diverging run [m/s], in (0, 1e8]. Default 1000."""
    control_period: float
    """Period of perception and the brain [s], in (0, 1e6], rounded to whole steps (at least one): they tick slower than the physics. Default 0.02."""

    def __init__(
        self,
        *,
        dt: float = 0.002,
        integrator: IntegratorName = "implicit",
        implicit_bending: bool = False,
        backend: BackendName = "native",
        gravity: float = 9.81,
        seed: int = 0,
        ground: bool = True,
        ground_height: float = 0.0,
        ground_stiffness: float = 2000.0,
        ground_damping: float = 1.0,
        ground_friction: float = 0.8,
        friction_slip_speed: float = 1e-05,
        max_speed: float = 1000.0,
        control_period: float = 0.02,
    ) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...
    def replace(self, **changes: Any) -> WorldParams: ...
    @staticmethod
    def fields() -> list[tuple[str, str]]: ...

class Box:
    """A box obstacle: centre [m], half extents along its own axes [m], yaw about z [rad]."""

    def __init__(self, *, center: Sequence[float], half_extents: Sequence[float], yaw: float = 0.0) -> None:
        """Raises ValueError naming the field if a half extent is <= 0 or a value is not finite."""
    @property
    def center(self) -> npt.NDArray[np.float64]:
        """Centre [m], (3,)."""
    @property
    def half_extents(self) -> npt.NDArray[np.float64]:
        """Half extents [m], (3,)."""
    @property
    def yaw(self) -> float:
        """Rotation about z [rad]."""

class Sphere:
    """A sphere obstacle: centre [m], radius [m]."""

    def __init__(self, *, center: Sequence[float], radius: float) -> None:
        """Raises ValueError naming the field if the radius is <= 0 or a value is not finite."""
    @property
    def center(self) -> npt.NDArray[np.float64]:
        """Centre [m], (3,)."""
    @property
    def radius(self) -> float:
        """Radius [m]."""

class Cylinder:
    """An upright cylinder obstacle (axis z): centre [m] (half way up), radius [m], height [m]."""

    def __init__(self, *, center: Sequence[float], radius: float, height: float) -> None:
        """Raises ValueError naming the field if the radius or height is <= 0 or a value is not finite."""
    @property
    def center(self) -> npt.NDArray[np.float64]:
        """Centre [m], (3,)."""
    @property
    def radius(self) -> float:
        """Radius [m]."""
    @property
    def height(self) -> float:
        """Height [m]."""

class Mesh:
    """A triangle-mesh obstacle: a static surface (a shell, touched from either side; a closed mesh
    has no solid inside). vertices [m], (n, 3); triangles, (m, 3) 0-based vertex indices, each of
    non-zero area. Each triangle is a broadphase entry of the world: large meshes stay cheap."""

    def __init__(self, *, vertices: npt.ArrayLike, triangles: npt.ArrayLike) -> None:
        """Raises ValueError naming the field: a wrong shape, a non-finite vertex, an index outside the
        vertices, a triangle of zero area, no triangle.
        """
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """Vertices [m], (n, 3) (a copy)."""
    @property
    def triangles(self) -> npt.NDArray[np.int32]:
        """Triangles, (m, 3) vertex indices (a copy)."""

Shape = Box | Sphere | Cylinder | Mesh

def backends() -> list[str]:
    """Names of the mechanics backends this build has (WorldParams.backend), 'native' first; 'bullet' only where Bullet was found at build time."""

def signed_distance(shape: Shape, point: Sequence[float]) -> tuple[float, npt.NDArray[np.float64]]:
    """Signed distance [m] from a point (finite, else ValueError) to the shape's surface (< 0 inside) and the outward unit normal.
    A Mesh is a surface: its distance is unsigned (>= 0), the normal points from its nearest point to the point."""

def signed_distances(shape: Shape, points: npt.ArrayLike) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """signed_distance of many points at once: points [m], an (n, 3) array of finite real numbers (else
    ValueError naming the entry); returns (distances [m], (n,), < 0 inside; outward unit normals, (n, 3)),
    each row the same numbers as signed_distance(shape, points[i])."""

class Perception:
    """What a millipede sensed at a control tick. Angles rad (+ = left), distances m."""

    @property
    def time(self) -> float:
        """Simulated time [s]."""
    @property
    def touch(self) -> tuple[bool, bool]:
        """Whether each antenna touches something: (left, right)."""
    @property
    def touch_distance(self) -> tuple[float, float]:
        """Distance along each antenna to its first contact [m] (its length if none): (left, right)."""
    @property
    def smells_food(self) -> bool:
        """Whether food is within smell_range."""
    @property
    def food_distance(self) -> float:
        """Distance to the nearest food smelled [m]."""
    @property
    def food_bearing(self) -> float:
        """Direction of the nearest food, relative to the heading [rad]."""
    @property
    def left_minus_right(self) -> float:
        """Smell concentration at the left antenna tip minus the right one."""
    @property
    def objective_turn(self) -> float:
        """What is left of the objective turn [rad]."""
    @property
    def home_distance(self) -> float:
        """Distance from the head to home (where the millipede was placed, then where it last ate), in the ground plane [m]: the path integrator's vector."""
    @property
    def home_bearing(self) -> float:
        """Direction of home relative to the head's heading [rad], + = left."""
    @property
    def position(self) -> tuple[float, float]:
        """Where the head is in the ground plane: (x, y) [m]."""

class BrainControl:
    """The door through which a brain mode steers, handed to its control(perception, brain); valid
    during that call only (used later it raises RuntimeError)."""

    def set_objective_turn(self, angle: float) -> None:
        """Sets the objective turn [rad], + = left, relative to the head's heading now; finite."""
    def uniform(self) -> float:
        """A uniform number in [0, 1) from the world's seeded stream."""
    def set_backward(self, backward: bool) -> None:
        """Walks backward (True: the legs push forward and swing back, the coordination rules mirrored) or forward (False). It stays so until changed."""
    def set_gear(self, duty: float) -> None:
        """Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. A slower gear acts from the next step; a faster one is shifted into at MillipedeParams.gear_shift_rate (Millipede.set_gear). It stays until changed; the measured duty runs above the nominal one in the faster gears (docs/gait.md). ValueError naming the value outside the range, TypeError if not a number."""

class CommandMode:
    """A brain mode that steers by commands handed to it between steps."""

    def __init__(self, name: str = "agent", priority: int = 1000) -> None:
        """name: what Millipede.brain_mode reports while it steers (default 'agent'); priority: an int,
        higher wins (default 1000, above every built-in mode).
        """
    @property
    def name(self) -> str:
        """What Millipede.brain_mode reports while it steers."""
    @property
    def priority(self) -> int:
        """Its priority (higher wins)."""
    @property
    def pending(self) -> bool:
        """Whether a command waits for the next control tick."""
    def command(self, turn: float, backward: bool = False) -> None:
        """Hands it a command, applied at the next control tick: turn, the objective turn [rad, + = left]
        relative to the heading then (finite); backward: walk backward (default False).
        """
    def wants_control(self, perception: Perception) -> bool:
        """Always True."""

class Food:
    """A food source: id, position (x, y) [m], amount."""

    @property
    def id(self) -> int:
        """Id given by World.add_food."""
    @property
    def position(self) -> tuple[float, float]:
        """(x, y) [m]."""
    @property
    def amount(self) -> float:
        """Amount (> 0)."""

class Event:
    """Something that happened: time [s], kind ('ate'), millipede index, food id."""

    @property
    def time(self) -> float:
        """[s]"""
    @property
    def kind(self) -> str:
        """'ate'"""
    @property
    def millipede(self) -> int:
        """Index of the millipede."""
    @property
    def food(self) -> int:
        """Id of the food."""

class Energy:
    """Mechanical energy of one millipede [J]."""

    @property
    def kinetic(self) -> float:
        """Sum of m |v|^2 / 2 [J]."""
    @property
    def spring(self) -> float:
        """Sum of k_s (l - L)^2 / 2 over the links [J]."""
    @property
    def gravity(self) -> float:
        """Sum of m g z [J]."""
    @property
    def ground(self) -> float:
        """Penalty energy of ground contacts, sum of k_g depth^2 / 2 [J]."""
    @property
    def legs(self) -> float:
        """Penalty energy of the planted legs (foot contact, rigidity) [J]."""
    @property
    def total(self) -> float:
        """kinetic + spring + gravity + ground [J]."""
    def as_dict(self) -> dict[str, float]:
        """The fields as a dict {name: J}: kinetic, spring, gravity, ground, legs, total."""

class Profile:
    """Where World.step's time went (like Box2D's b2Profile): seconds of the steady clock
    (wall time of the stepping thread) in each stage of a step, summed over the steps taken
    while World.profiling is on, since it was turned on or World.reset_profile() was called.
    """

    @property
    def checkpoint(self) -> float:
        """Stage checkpoint: the rollback's checkpoint, the copies of the state it keeps [s]."""
    @property
    def index(self) -> float:
        """Stage index: the bodies' bounding boxes and the grid over them (two or more bodies) [s]."""
    @property
    def control(self) -> float:
        """Stage control: perception and the brains, on control ticks [s]."""
    @property
    def near(self) -> float:
        """Stage near: the obstacles near each body [s]."""
    @property
    def legs(self) -> float:
        """Stage legs: the coordination rules, swing motion, touch-downs and lift-offs [s]."""
    @property
    def mechanics(self) -> float:
        """Stage mechanics: the backend's step, whole (loads + solve + update, and the contacts between
        bodies) [s].
        """
    @property
    def loads(self) -> float:
        """Mechanics: loads and their Jacobians (native backend; 0 under Bullet) [s]."""
    @property
    def solve(self) -> float:
        """Mechanics: the integrator (native backend; 0 under Bullet) [s]."""
    @property
    def update(self) -> float:
        """Mechanics: planted legs after the integration (native backend; 0 under Bullet) [s]."""
    @property
    def headings(self) -> float:
        """Stage headings: headings and obstacle hits [s]."""
    @property
    def check(self) -> float:
        """Stage check: the divergence check [s]."""
    @property
    def legless(self) -> float:
        """Stage legless: the headings of legless bodies, once per step(n) call [s]."""
    @property
    def other(self) -> float:
        """Stage other: eating and the recorders [s]."""
    @property
    def step(self) -> float:
        """All of World.step (the stages above and the rest) [s]."""
    @property
    def steps(self) -> int:
        """Steps taken while profiling."""
    @property
    def resolves(self) -> int:
        """Mechanics: solves of a body's step repeated while profiling (native backend): a speculative obstacle
        contact that the node did not reach, or whose force would pull, taken out, or one the prediction
        withheld that the node did not leave put in, and the step solved again (MODEL.md 5).
        """
    @property
    def motor_capped(self) -> int:
        """Mechanics: leg-steps whose motor was at its torque limit while profiling (Bullet backend: the
        hinge motor's impulse at motor_torque_limit dt, off the joint limits; 0 under native), out of
        steps x legs (MODEL.md 9).
        """
    def as_dict(self) -> dict[str, float]:
        """The timers as a dict {name: seconds} (and the counts 'steps', 'resolves' and 'motor_capped')."""

class Memory:
    """What a world holds in memory, part by part (World.memory): the bytes of the library's own
    arrays at their capacity, i.e. what they reserve. Capacity a step has not yet touched (the
    contacts' records, reserved for the worst case) is reserved but not resident: measured RSS can
    be lower. FCL's structures (the obstacles' tree and shapes) and the Bullet backend's are not
    counted.
    """

    @property
    def state(self) -> int:
        """What a step changes, of every millipede: node positions, velocities and headings, the legs'
        state, the brain's, bdf2's history; what World.get_state serialises [bytes].
        """
    @property
    def backups(self) -> int:
        """The rollback's checkpoint of that state, a copy (a failing step restores it) [bytes]."""
    @property
    def models(self) -> int:
        """What is fixed once a millipede is added: masses, rest lengths, pinned flags, and each
        millipede's block of fixed size (its parameters, models and perception) [bytes].
        """
    @property
    def lists(self) -> int:
        """Each millipede's own lists and caches: the obstacles near it, its contacts with other bodies,
        the antennas' broadphase buffer, its section frames by heading [bytes].
        """
    @property
    def scratch(self) -> int:
        """The step's working arrays: the legs' scratch, the loads and their Jacobians, the integrator's
        workspace, the records of the contacts decided after the solve and the state before the solve
        (under the native backend one set, shared by the bodies and sized to the longest; under
        Bullet the legs' scratch is each body's) [bytes].
        """
    @property
    def world(self) -> int:
        """The world's own arrays: the obstacles' boxes and meshes, the bodies' grid, food and events
        [bytes].
        """
    @property
    def recorders(self) -> int:
        """The recorders' samples, at the capacity reserved when each was made [bytes]."""
    @property
    def total(self) -> int:
        """The sum of the parts [bytes]."""
    def as_dict(self) -> dict[str, int]:
        """The parts as a dict {name: bytes}, and their 'total'."""

class Millipede:
    """A handle to one millipede of a World."""

    @property
    def index(self) -> int:
        """Index in the world's insertion order."""
    @property
    def params(self) -> MillipedeParams:
        """The MillipedeParams it was made with (a copy)."""
    @property
    def segments(self) -> int:
        """Number of sections N."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Node positions [m], (N, 3) float64, index 0 = head; a read-only view that follows step()."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Node velocities [m/s], (N, 3) float64; a read-only view."""
    @property
    def headings(self) -> npt.NDArray[np.float64]:
        """Section headings [rad], (N,) float64: the head's own, the others that of their front link."""
    def set_positions(self, positions: npt.ArrayLike) -> None:
        """Overwrites the node positions [m], an (N, 3) array; ValueError on NaN or shape."""
    def set_velocities(self, velocities: npt.ArrayLike) -> None:
        """Overwrites the node velocities [m/s], an (N, 3) array."""
    def set_pinned(self, node: int, pinned: bool = True) -> None:
        """Pins node `node` (0..N-1) where it is (it no longer moves), or frees it with pinned=False."""
    def is_pinned(self, node: int) -> bool:
        """Whether node `node` (0..N-1) is pinned."""
    def energy(self) -> Energy:
        """Mechanical energy now [J], an Energy."""
    @property
    def has_legs(self) -> bool:
        """Whether the sections carry legs."""
    @property
    def leg_angles(self) -> npt.NDArray[np.float64]:
        """Leg angles [rad], (N, 2) float64: column 0 = left, 1 = right, + = forward; a read-only view."""
    @property
    def leg_stance(self) -> npt.NDArray[np.bool_]:
        """Leg states, (N, 2) bool: True = foot on the ground (stance); a read-only view."""
    @property
    def leg_slipping(self) -> npt.NDArray[np.bool_]:
        """Feet that slipped in the last step, (N, 2) bool: True = the planted foot's horizontal force reached foot_friction times its normal load and the foot slid (MODEL.md 3); False for a swinging leg; a read-only view."""
    @property
    def leg_collisions(self) -> npt.NDArray[np.int64]:
        """Cumulative counts of leg-leg contact onsets of each leg, (N, 2) int64; a read-only view."""
    def leg_geometry(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Hips and feet of the legs now [m]: a pair of (N, 2, 3) arrays (copies)."""
    def set_objective_turn(self, angle: float) -> None:
        """Sets the objective turn [rad], + = left, relative to the head's current heading: the head turns toward it at turn_speed while its legs swing; the body follows."""
    @property
    def has_brain(self) -> bool:
        """Whether it has a brain."""
    @property
    def obstacle_hits(self) -> int:
        """How many times its body (a node or a leg) came into contact with an obstacle."""
    @property
    def brain_mode(self) -> str:
        """The brain mode in control at the last control tick: 'random_walk', 'track_food', 'avoid_obstacle', a user mode's name, or 'none'."""
    @property
    def perception(self) -> Perception:
        """What it sensed at the last control tick (a copy)."""
    @property
    def antenna_touch(self) -> npt.NDArray[np.bool_]:
        """(2,) bool, [left, right]: whether each antenna touched something at the last control tick; a view."""
    def add_brain_mode(self, mode: Any) -> None:
        """Adds a user brain mode (a millipede.CommandMode, a millipede.BrainMode or any object with name, priority, wants_control(perception) and control(perception, brain)). It competes by priority with random_walk (0), track_food (10) and avoid_obstacle (20)."""
    @property
    def objective_turn(self) -> float:
        """What is left of the objective turn [rad], + = left."""
    @property
    def walking_backward(self) -> bool:
        """Whether it walks backward: every leg pushes forward and swings back, the coordination rules mirrored; the head still steers. Default False (a brain sets it through BrainControl.set_backward)."""
    @walking_backward.setter
    def walking_backward(self, backward: bool) -> None: ...
    def set_gear(self, duty: float) -> None:
        """Shifts gear while walking: sets the legs' nominal duty factor (the fraction of a cycle a leg is planted) to duty, in [0.2, 0.85], through the leg speeds: swing_speed = S duty, push_speed = S (1 - duty) [rad/s], S = the MillipedeParams' push_speed + swing_speed (4 rad/s by default), held constant. A slower gear acts from the next step; a faster one is shifted into at MillipedeParams.gear_shift_rate (0.17 a second by default: gear falls step by step to it, gear_set is the gear asked for). It stays until changed; the measured duty runs above the nominal one in the faster gears (docs/gait.md). ValueError naming the value outside the range, TypeError if not a number."""
    @property
    def gear(self) -> float:
        """The nominal duty factor walked now: swing / (push + swing) of gear_speeds (during a shift to a faster gear, between the old gear and gear_set). A turning head's legs walk in MillipedeParams.turn_gear instead while it is faster, which this does not show."""
    @property
    def gear_set(self) -> float:
        """The gear set: the nominal duty of the last set_gear (the creature's own until then); gear reaches it at once if it is slower, at gear_shift_rate if faster."""
    @property
    def gear_speeds(self) -> tuple[float, float]:
        """The leg speeds walked now, (push_speed, swing_speed) [rad/s]: the MillipedeParams' until set_gear changes them."""
    @property
    def placement(self) -> dict[str, Any]:
        """Where and how it was added (a new dict): position (x, y) [m], height [m] or None (resting on the ground), heading [rad], random_legs, brain."""
    @property
    def user_mode_count(self) -> int:
        """Number of user brain modes added with add_brain_mode."""
    @property
    def python_mode_count(self) -> int:
        """Number of its user brain modes written in Python (not CommandModes): a world with one is stepped by Python threads in millipede.rollout (the C++ pool's threads would call into Python)."""
    world: World
    """The World that owns it."""

class Recorder:
    """A history of one millipede sampled every `every` steps, kept in C++ (arrays are copies)."""

    @property
    def millipede(self) -> int:
        """Index of the recorded millipede."""
    @property
    def every(self) -> int:
        """Sampling interval [steps]."""
    @property
    def samples(self) -> int:
        """Number of samples T."""
    @property
    def times(self) -> npt.NDArray[np.float64]:
        """Sample times [s], (T,)."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Node positions [m], (T, N, 3)."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Node velocities [m/s], (T, N, 3)."""
    @property
    def headings(self) -> npt.NDArray[np.float64]:
        """Section headings [rad], (T, N)."""
    @property
    def leg_angles(self) -> npt.NDArray[np.float64]:
        """Leg angles [rad], (T, N, 2)."""
    @property
    def leg_stance(self) -> npt.NDArray[np.bool_]:
        """Leg states, (T, N, 2) bool, True = stance."""
    @property
    def collisions(self) -> npt.NDArray[np.int64]:
        """Cumulative leg-leg contact onsets of each leg, (T, N, 2) int64."""
    @property
    def brain_modes(self) -> npt.NDArray[np.int32]:
        """Brain mode in control at each sample, (T,) int32: -1 = none, else an index into brain_mode_names."""
    @property
    def brain_mode_names(self) -> list[str]:
        """Names of the brain modes by index: random_walk, track_food, avoid_obstacle, then the millipede's user modes."""
    @property
    def antenna_touch(self) -> npt.NDArray[np.bool_]:
        """Antenna touches at each sample, (T, 2) bool: [left, right]."""
    @property
    def energies(self) -> npt.NDArray[np.float64]:
        """Energy at each sample [J], (T, 5): kinetic, spring, gravity, ground, legs."""
    @property
    def segments(self) -> int:
        """Number of sections N of the recorded millipede."""
    def clear(self) -> None:
        """Drops the samples taken so far."""
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes this recorder (with its world's spec and events) to .npz or .h5; see
        millipede.Recording.save.
        """
    world: World
    """The World that made it."""
    spec: dict[str, Any] | None
    """The world's spec when the recorder was made (World.to_spec), or None (Python brain modes)."""

class World:
    """The simulated world."""

    def __init__(self, params: WorldParams | None = None) -> None:
        """Makes a world from WorldParams (the defaults if None); ValueError if they are invalid."""
    @property
    def params(self) -> WorldParams:
        """The WorldParams it was made with (a copy)."""
    def add_millipede(
        self,
        params: MillipedeParams | None = None,
        position: Sequence[float] = (0.0, 0.0),
        heading: float = 0.0,
        random_legs: bool = False,
        brain: bool = True,
    ) -> Millipede:
        """Adds a millipede and returns its handle.

        params: MillipedeParams (the defaults if None).
        position: head position (x, y) [m], or (x, y, height) with the height [m] of the node
            centres above the ground; without a height the body rests on the ground.
        heading: heading of the head [rad], counter-clockwise from +x; the body trails behind.
        random_legs: False plants every leg at angle 0; True draws each leg's angle and state
            (stance/swing) independently from the world's seeded random stream.
        brain: True (default): perception and brain modes steer it; False: it walks toward its
            objective (set_objective_turn; 0 = straight on).
        Raises ValueError naming the field and the value on bad input.
        """
    def add_food(self, position: Sequence[float], amount: float = 1.0) -> int:
        """Adds food at position (x, y) [m] with amount (> 0); returns its id. ValueError on NaN or amount <= 0."""
    def set_height_field(self, heights: npt.ArrayLike, spacing: float, origin: Sequence[float] = (0.0, 0.0)) -> None:
        """Sets a height-field terrain: heights [m] above ground_height, a 2-D array (ny, nx) with
        heights[j, i] at origin + (i, j) * spacing [m]; bilinear in between, flat beyond the edges.
        Only before any millipede is added. ValueError naming the field on a bad shape, NaN, ...
        """
    def ground_height_at(self, x: float, y: float) -> float:
        """Ground height at (x, y) [m] (the plane, or the terrain); x, y finite [m]."""
    @property
    def food(self) -> list[Food]:
        """The food not eaten yet (copies), in id order."""
    @property
    def events(self) -> list[Event]:
        """Everything that happened (copies): Event(time, kind, millipede, food)."""
    def add_recorder(self, millipede: int = 0, every: int = 10, seconds: float = 60.0) -> Recorder:
        """Starts recording millipede `millipede` every `every` steps (and now), in C++, with room reserved for `seconds` of simulated time. Returns a Recorder; it lives as long as the world."""
    def add_obstacle(self, shape: Shape) -> int:
        """Adds a static obstacle (Box, Sphere, Cylinder or Mesh) and returns its id (0, 1, ...). Bodies touch it through contact forces."""
    @property
    def obstacles(self) -> list[Shape]:
        """The obstacles, in id order (copies)."""
    @property
    def millipedes(self) -> list[Millipede]:
        """The millipedes, in insertion order (a new list of handles each time)."""
    def step(self, n: int = 1) -> None:
        """Advances n physics steps of dt (an integer, 0 <= n <= 2^62; default 1), releasing the GIL
        meanwhile. Raises SimulationError if the run diverges (the world keeps its last finite
        state), KeyboardInterrupt on Ctrl-C (the world stops at a step boundary: as if step(k)
        had been called with the k steps taken), WorldInUseError if another thread is stepping or
        changing this world, or if called from inside its own step (a brain mode).
        """
    def run(self, seconds: float) -> None:
        """Advances by `seconds` of simulated time [s] (finite, >= 0): round(seconds / dt) steps,
        as step() does (GIL released, Ctrl-C answered, SimulationError on divergence).
        """
    def steps_for(self, seconds: float) -> int:
        """The number of steps run(seconds) takes: round(seconds / dt)."""
    @property
    def stepping(self) -> bool:
        """Whether the world is being stepped now (by any thread)."""
    @property
    def time(self) -> float:
        """Simulated time [s] = step_count * dt."""
    @property
    def step_count(self) -> int:
        """Number of steps taken since the world was made."""
    @property
    def profiling(self) -> bool:
        """Whether the per-stage timers of World.profile run (a bool; default False: the clock reads
        cost ~7% of a step of one 20-segment creature). Turning it on resets the profile; turning
        it off keeps what it measured.
        """
    @profiling.setter
    def profiling(self, on: bool) -> None: ...
    @property
    def profile(self) -> Profile:
        """Where the time of the steps went since profiling was turned on or reset: a Profile
        (seconds per stage; all zero while profiling is off).
        """
    def reset_profile(self) -> None:
        """Sets every timer of World.profile back to zero."""
    @property
    def memory(self) -> Memory:
        """The bytes the world's arrays reserve, part by part: a Memory (state, backups, models,
        lists, scratch, world, recorders, and their total).
        """
    def get_state(self) -> bytes:
        """Everything needed to continue, as bytes: set_state(get_state()) in a world of the same configuration, then stepping, is bitwise identical to never stopping."""
    def set_state(self, state: bytes) -> None:
        """Restores a get_state() blob. The world must have the same configuration; otherwise ValueError naming the first difference, and nothing changes. Views stay valid."""
    @property
    def height_field(self) -> dict[str, Any] | None:
        """The height-field terrain as set by set_height_field (a dict: heights (ny, nx) [m], spacing [m], origin (x0, y0) [m]), or None."""
    @property
    def food_added(self) -> list[Food]:
        """Every food source ever added, eaten or not (copies), in id order."""
    def to_spec(self, state: bool | None = None) -> dict[str, Any]:
        """The world as a plain dict (see the module docstring). ``state``: None (default) adds
        the node positions, or the state blob, only if the world differs from what building the
        spec gives (so the spec continues bitwise); True always adds the state blob; False never
        (the spec of the world as built). TypeError for a ``state`` that is not None or a bool.
        """
    @staticmethod
    def from_spec(spec: dict[str, Any], source: str | None = None) -> World:
        """Builds the world a spec describes (:func:`to_spec`); with a ``state`` the world is
        restored to it. ``source`` (a file name) goes into error messages. Raises
        :class:`ScenarioError` naming the key of a bad value (nesting deeper than 32 levels
        too).
        """

def step_all(worlds: Sequence[World], seconds: float, threads: int | None = None) -> None:
    """Advances every world by `seconds` [s] of simulated time on `threads` C++ worker threads
    (None: one per core, never more than there are worlds), the GIL released; each world is run
    by one thread for the whole time and ends bitwise where it ends alone. A world that fails
    does not stop the others: BatchError afterwards lists the failed ones (a world another
    thread is stepping fails with WorldInUseError, untouched). Ctrl-C: no further world is
    started, the ones being stepped stop within 1000 steps at a step boundary, then
    KeyboardInterrupt. ValueError if seconds < 0 or not finite, threads < 0, or a world
    appears twice."""

def leg_geometry(
    params: MillipedeParams,
    positions: npt.ArrayLike,
    headings: npt.ArrayLike,
    angles: npt.ArrayLike,
    stance: npt.ArrayLike,
    world: World | None = None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """The hips and feet of the legs [m] in a pose given by its arrays (a recorded frame), as
    Millipede.leg_geometry() places them, by the library's own leg model.

    params: the MillipedeParams the millipede was made with (legs=True).
    positions: node positions [m], (N, 3) with N = params.segments, or (T, N, 3) for T frames.
    headings: section headings [rad], (N,) or (T, N) (Recorder.headings).
    angles: leg angles [rad], (N, 2) or (T, N, 2): column 0 = left, 1 = right, + = forward.
    stance: leg states, (N, 2) or (T, N, 2) bool (or 0/1 integers): True = planted.
    world: the World whose ground the feet stand on (ground_height and height field);
        None (default): the plane z = 0.
    Returns (hips, feet), two new arrays (N, 2, 3) or (T, N, 2, 3) [m].

    A swinging foot is where the live one is, bit for bit (at the full swing_lift: under an
    overhanging obstacle a live foot may be lifted less). A planted foot stands at its anchor,
    which the arrays do not hold: it is put where the leg would plant it now (at its reach along
    its angle, on the ground), on the same ray from the hip as the live anchor, within the leg's
    rigidity compliance of it (a leg held at its joint limit: on the limit's ray, its anchor
    off it by as far as the body walked past). ValueError naming the argument on a bad shape, a mismatched N or
    a NaN; TypeError on a wrong type."""

def headings_from_positions(positions: npt.ArrayLike, previous: npt.ArrayLike | None = None) -> npt.NDArray[np.float64]:
    """The section headings [rad] that node positions alone give, as the library turns a legless
    body's sections (and Millipede.set_positions sets them): section k >= 1 along its front link,
    atan2 of x[k-1] - x[k] in the ground plane. (A legged body's sections with a planted foot keep
    their heading: use the recorded headings where there are some.)

    positions: node positions [m], (N, 3) or (T, N, 3) for T frames.
    previous: headings [rad], (N,) or (T, N), kept where the positions give none (the head, which
        turns by itself, and any section whose front link is vertical): then bit for bit what the
        library computes. None (default): the head takes the heading of the first section behind
        it that has one, such a section its front neighbour's (a lone node: 0).
    Returns a new array (N,) or (T, N) [rad]. ValueError naming the argument on a bad shape or a NaN."""
