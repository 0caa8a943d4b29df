"""Kinematic + static-load prototype of the millipede's leg-coordination rules.

Prototype for the C++ library `millipede` (see /work/shared/MODEL.md sections 3, 4, 8).
Everything is vectorised over B independent random starts ("batch"), 2 sides and
N sections: every per-leg array has shape (B, 2, N)  [batch, side (0 = left, 1 = right),
section (0 = head ... N-1 = tail)].

Model
-----
* Hip of section k at body-axis x_k = -k L, lateral offset +-w/2.  Leg = rigid rod of
  length l_leg, one DOF theta in the horizontal plane (theta > 0 = forward), limited to
  [-theta_max, +theta_max].  Left foot at (x_k + l sin theta, +w/2 + l cos theta), right
  foot mirrored.
* Two states per leg: STANCE (theta decreases at push_speed) and SWING (theta increases
  at swing_speed).  Touch-down (swing -> stance) at +theta_max.  Lift-off (stance ->
  swing) at -theta_max, or earlier/later as the coordination rules below say.
* Adjacent legs on one side are capsules of radius r; they collide when the exact 2-D
  segment-segment distance < 2 r.  A step that would make a pair collide is resolved by
  the yield rule (Y) - this is the hard constraint, the others are coordination rules.
* Static load model (only used by the load rules): each section has weight 1 (units of
  one section's weight).  A section with >= 1 stance leg is "supported" and its load is
  shared equally by its stance legs.  The weight of an unsupported section goes to the
  nearest supported sections on either side by the lever rule (simply supported beam:
  share to support a = (b - i)/(b - a)); if it has a supported neighbour only on one side
  (an unsupported head or tail run) everything goes to that side.  A leg's normalised
  load is load / 0.5 (1 = its nominal half of its own section).

Coordination rules (flags of Rules; each reads only what its docstring says)
--------------------------------------------------------------------------------
Y   yield on contact (hard constraint).  policy 'direct': the ANTERIOR leg of a colliding
    pair yields if it is in stance (it lifts off early); otherwise the posterior swing leg
    stalls.  policy 'retrograde': the POSTERIOR leg yields if in swing (touches down
    early); otherwise the anterior stance leg stalls.  Reads: own + ipsilateral neighbour
    geometry.
E   proximity excitation (anticipated yield): a stance leg lifts off as soon as its
    posterior ipsilateral neighbour is in swing and closer than sense_dist (segment
    distance, > 2 r) - i.e. it lifts before the posterior leg actually hits it.
    Reads: own state, posterior neighbour's state and angle (distance).
E_any  variant of E: the stance leg lifts when ANY posterior neighbour (stance too) comes
    closer than sense_dist (matters only when legs have unequal speeds).
S   swing stall: a swinging leg that would come closer than 2 r + stall_margin to its
    anterior neighbour holds its angle this step (waits in the air).  Matters only when
    legs have unequal speeds or the anterior leg is held by the LR gate.  Reads: own + anterior neighbour angle/state.
W   wait at PEP: a stance leg that reaches -theta_max does not lift off by itself; it
    stays planted (stalls) until a trigger (E, Y or LR) lifts it.  The tail leg (no
    posterior neighbour) is exempt: it lifts at -theta_max, it is the pacemaker.
    Optional timeout wait_max (s).  Reads: own angle/state, neighbour existence.
LR  left-right coupling, lr_mode:
    'gate'          RECOMMENDED (contralateral: the two legs of ONE section read each
                    other, which stretches the locality rule): a leg at its PEP lifts
                    (voluntarily: tail at PEP, or E) only if its partner is at its PEP or
                    already in swing - the leader waits for the lagger.
    'gate_tail'     the same, for the two tail (pacemaker) legs only.
    'contra_excite' a stance leg in late stance (theta <= lr_theta) lifts off while its
                    partner is in swing (the lagger is pulled forward).
    'contra_pep'    the partner's swing releases a leg waiting at its PEP (+ late-stance
                    catch-up, as contra_excite, for the tail legs).
    'load_pep'      strictly local (reads its OWN load only): as contra_pep with "own
                    normalised load >= lr_load" in place of "partner in swing".
    'load_tail'     strictly local: a tail leg in late stance lifts off when its own load
                    >= lr_load; no LR rule for the other legs.
U   plain unloading rule (for comparison): a stance leg may not lift off (at PEP, by E
    or LR) while its normalised load > u_load; it waits planted.  Y still forces it.
C1  Cruse rule 1 (ipsilateral): a stance leg may not lift off at PEP while its posterior
    neighbour is in swing (waits).
C2  Cruse rule 2: a posterior touch-down excites anterior lift-off: within c2_window s
    after its posterior neighbour touched down, a stance leg with theta <= c2_theta lifts.
PS  load-based push-speed modulation (option (a), speed variant): stance speed =
    push_speed * (normalised load) ** ps_gain (clipped to [0.5, 2] x push_speed).

Measures (MODEL.md 8) are in measure(): coherence R, mean lag, convergence time,
left-right phase, duty factor, stepping frequency, collisions per leg per cycle.
Sign convention: dphi_k = phase of anterior leg k at a touch-down of posterior leg k+1.
In a DIRECT wave (tail -> head, posterior touches down first, anterior lags by a small
fraction f of a cycle) dphi ~ 1 - f, so the mean lag arg(mean exp(2 pi i dphi))/2 pi
is NEGATIVE (~ -f).  Direct <=> lag < 0.  Retrograde <=> lag > 0.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np


# --------------------------------------------------------------------------- parameters
@dataclasses.dataclass
class Params:
    n_sections: int = 20
    link_length: float = 0.01          # L (m)
    body_width: float = 0.008          # w (m)
    leg_length_ratio: float = 3.0      # l_leg / L
    leg_radius: float = 0.0005         # capsule radius r (m)
    theta_max: float = math.radians(20.0)
    push_speed: float = 1.0            # stance angular speed (rad/s)
    swing_speed: float = 3.0           # swing angular speed (rad/s)
    dt: float = 0.001                  # s
    speed_jitter: float = 0.0          # per-leg relative std of push and swing speeds

    @property
    def leg_length(self) -> float:
        return self.leg_length_ratio * self.link_length

    @property
    def nominal_period(self) -> float:
        """Cycle of a free leg: 2 theta_max / push + 2 theta_max / swing."""
        return 2 * self.theta_max * (1 / self.push_speed + 1 / self.swing_speed)

    @property
    def nominal_duty(self) -> float:
        return self.swing_speed / (self.push_speed + self.swing_speed)


@dataclasses.dataclass
class Rules:
    yield_policy: str = "direct"       # 'direct' | 'retrograde' | 'none' (legs pass through)
    E: bool = True                     # proximity excitation by the approaching posterior leg
    sense_margin: float = 0.002        # sense_dist = 2 r + sense_margin (m)
    E_any: bool = False                # E also when the posterior neighbour is in stance
    S: bool = False                    # swing stall: don't close in on a swinging anterior leg
    stall_margin: float = 0.001        # m; S acts below 2 r + stall_margin
    W: bool = True                     # wait planted at PEP for a trigger (tail exempt)
    wait_max: float = math.inf         # s; timeout of W
    lr_mode: str = "gate"   # 'none'|'gate'|'gate_tail'|'contra_excite'|'contra_pep'|'load_pep'|'load_tail'
    lr_theta: float = 0.0              # rad; LR acts only in late stance, theta <= lr_theta
    lr_window: float = math.inf        # rad; gate: partner in swing counts as ready only
                                       # while its angle <= -theta_max + lr_window
    lr_load: float = 1.5               # normalised load threshold for lr_mode 'load'
    U: bool = False                    # plain unloading rule
    u_load: float = 1.5
    C1: bool = False                   # Cruse rule 1
    C2: bool = False                   # Cruse rule 2
    c2_window: float = 0.05            # s
    c2_theta: float = 0.0              # rad
    PS: bool = False                   # load-modulated push speed
    ps_gain: float = 1.0

    def needs_load(self) -> bool:
        return self.lr_mode in ("load_pep", "load_tail") or self.U or self.PS


def recommended_rules(**overrides) -> Rules:
    """The rule set recommended in REPORT.md (v2).  Rules() defaults are the earlier v1 set
    (LR gate on every section, no E_any / S) that tables 6.1-6.6 of the report used."""
    kw = dict(yield_policy="direct", E=True, E_any=True, S=True, W=True,
              lr_mode="gate_tail", lr_window=0.05)
    kw.update(overrides)
    return Rules(**kw)


# --------------------------------------------------------------------------- geometry
def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _pt_seg(px, py, ax, ay, bx, by):
    """Distance from point p to segment ab (all arrays, broadcast)."""
    abx, aby = bx - ax, by - ay
    t = ((px - ax) * abx + (py - ay) * aby) / (abx * abx + aby * aby)
    t = np.clip(t, 0.0, 1.0)
    dx, dy = px - (ax + t * abx), py - (ay + t * aby)
    return np.sqrt(dx * dx + dy * dy)


def seg_seg_dist(p1x, p1y, q1x, q1y, p2x, p2y, q2x, q2y):
    """Exact 2-D segment-segment distance: 0 if they properly cross, else the minimum of
    the four endpoint-to-segment distances."""
    d1 = _cross(q1x - p1x, q1y - p1y, p2x - p1x, p2y - p1y)
    d2 = _cross(q1x - p1x, q1y - p1y, q2x - p1x, q2y - p1y)
    d3 = _cross(q2x - p2x, q2y - p2y, p1x - p2x, p1y - p2y)
    d4 = _cross(q2x - p2x, q2y - p2y, q1x - p2x, q1y - p2y)
    inter = (d1 * d2 < 0) & (d3 * d4 < 0)
    d = np.minimum(np.minimum(_pt_seg(p1x, p1y, p2x, p2y, q2x, q2y),
                              _pt_seg(q1x, q1y, p2x, p2y, q2x, q2y)),
                   np.minimum(_pt_seg(p2x, p2y, p1x, p1y, q1x, q1y),
                              _pt_seg(q2x, q2y, p1x, p1y, q1x, q1y)))
    return np.where(inter, 0.0, d)


def pair_dist(theta, p: Params):
    """Distance between leg k (anterior) and leg k+1 (posterior) on the same side, for
    every adjacent pair.  theta (..., N) -> (..., N-1).  Computed for the left side; the
    right side is its mirror image, so the same formula serves both."""
    L, l, hw = p.link_length, p.leg_length, 0.5 * p.body_width
    N = theta.shape[-1]
    x = -L * np.arange(N)
    fx = x + l * np.sin(theta)
    fy = hw + l * np.cos(theta)
    hy = np.full_like(fx, hw)
    return seg_seg_dist(x[:-1] + 0 * fx[..., :-1], hy[..., :-1], fx[..., :-1], fy[..., :-1],
                        x[1:] + 0 * fx[..., 1:], hy[..., 1:], fx[..., 1:], fy[..., 1:])


# --------------------------------------------------------------------------- load model
def leg_loads(stance, p: Params):
    """Static load sharing.  stance (B, 2, N) bool -> (normalised leg load (B, 2, N),
    unsupported-body flag (B,) , longest unsupported run (B,))."""
    B, _, N = stance.shape
    cnt = stance.sum(axis=1)                                   # (B, N) stance legs/section
    sup = cnt > 0
    ar = np.arange(N)
    a = np.maximum.accumulate(np.where(sup, ar, -1), axis=1)   # nearest support at/ahead
    b = np.minimum.accumulate(np.where(sup, ar, N)[:, ::-1], axis=1)[:, ::-1]  # at/behind
    has_a, has_b = a >= 0, b < N
    span = np.where(has_a & has_b, b - a, 1).astype(float)
    wa = np.where(has_a & has_b, (b - ar) / np.where(span == 0, 1, span), np.where(has_a, 1.0, 0.0))
    wa = np.where(sup, 1.0, wa)
    wb = np.where(sup, 0.0, 1.0 - wa)
    wb = np.where(has_b, wb, 0.0)
    off = (np.arange(B) * N)[:, None]
    ia = np.where(has_a, a, 0) + off
    ib = np.where(has_b, b, 0) + off
    sec_load = (np.bincount(ia.ravel(), weights=(wa * has_a).ravel(), minlength=B * N)
                + np.bincount(ib.ravel(), weights=(wb * has_b).ravel(), minlength=B * N)
                ).reshape(B, N)
    per_leg = np.where(sup, sec_load / np.maximum(cnt, 1), 0.0)          # weight units
    load = 2.0 * per_leg[:, None, :] * stance                           # normalised
    falling = ~sup.any(axis=1)
    # longest run of unsupported sections
    run = np.zeros(B, int)
    cur = np.zeros(B, int)
    for k in range(N):
        cur = np.where(sup[:, k], 0, cur + 1)
        run = np.maximum(run, cur)
    return load, falling, run


# --------------------------------------------------------------------------- initial state
def random_start(p: Params, B: int, rng: np.random.Generator):
    """Angle uniform in [-theta_max, theta_max], state uniform stance/swing, independently
    for every leg.  Physically impossible starts (two neighbours overlapping) are removed
    by re-drawing the posterior leg of the overlapping pair (angle and state) until no pair
    overlaps: a rejection sample of the uniform distribution on valid configurations, with
    no pattern imposed."""
    N = p.n_sections
    theta = rng.uniform(-p.theta_max, p.theta_max, (B, 2, N))
    stance = rng.random((B, 2, N)) < 0.5
    for _ in range(1000):
        bad = pair_dist(theta, p) < 2 * p.leg_radius                 # (B, 2, N-1)
        if not bad.any():
            break
        post = np.zeros_like(stance)
        post[..., 1:] = bad
        n = int(post.sum())
        theta[post] = rng.uniform(-p.theta_max, p.theta_max, n)
        stance[post] = rng.random(n) < 0.5
    return theta, stance


# --------------------------------------------------------------------------- simulation
@dataclasses.dataclass
class Result:
    params: Params
    rules: Rules
    t_end: float
    td: np.ndarray          # (B, 2, N, K) touch-down times (nan padded)
    n_td: np.ndarray        # (B, 2, N)
    lo: np.ndarray          # (B, 2, N, K) lift-off times
    n_lo: np.ndarray
    coll: np.ndarray        # (B, n_bins) contact (yield) events per nominal-cycle bin
    stance_steps: np.ndarray  # (B, 2, N) steps in stance during the measuring window
    win_steps: int
    max_load: np.ndarray    # (B,) max normalised leg load over the measuring window
    max_run: np.ndarray     # (B,) longest unsupported run over the measuring window
    falling: np.ndarray     # (B,) steps with no section supported (measuring window)
    wait_frac: np.ndarray   # (B,) fraction of leg-steps spent waiting planted (window)
    trace: np.ndarray = None  # (n, 2, N) stance of start 0 (if traced)
    theta_trace: np.ndarray = None


def simulate(p: Params, r: Rules, B: int = 200, n_cycles: float = 30.0, seed: int = 0,
             measure_last: float = 8.0, init=None, trace_every: int = 0) -> Result:
    """Run B random starts for n_cycles nominal cycles.  trace_every > 0 stores the
    stance state of start 0 every trace_every steps in Result.trace (n, 2, N)."""
    rng = np.random.default_rng(seed)
    N = p.n_sections
    theta, stance = random_start(p, B, rng) if init is None else (init[0].copy(), init[1].copy())
    T0 = p.nominal_period
    n_steps = int(round(n_cycles * T0 / p.dt))
    win_start = n_steps - int(round(measure_last * T0 / p.dt))
    K = int(n_cycles * 6) + 20
    td = np.full((B, 2, N, K), np.nan)
    lo = np.full((B, 2, N, K), np.nan)
    n_td = np.zeros((B, 2, N), int)
    n_lo = np.zeros((B, 2, N), int)
    n_bins = int(math.ceil(n_cycles)) + 1
    coll = np.zeros((B, n_bins))
    stance_steps = np.zeros((B, 2, N))
    max_load = np.zeros(B)
    max_run = np.zeros(B, int)
    falling_cnt = np.zeros(B)
    wait_cnt = np.zeros(B)
    tmax, dt = p.theta_max, p.dt
    two_r = 2 * p.leg_radius
    sense = two_r + r.sense_margin
    is_tail = np.zeros((B, 2, N), bool)
    is_tail[..., -1] = True
    waiting_since = np.full((B, 2, N), np.nan)
    last_td = np.full((B, 2, N), -np.inf)       # own last touch-down time (for C2)
    prev_hit = np.zeros((B, 2, N - 1), bool)
    traces, th_traces = [], []
    # per-leg speeds (identical legs unless speed_jitter > 0)
    jit = lambda: np.clip(1 + p.speed_jitter * rng.standard_normal((B, 2, N)), 0.5, 1.5)
    push_leg = p.push_speed * jit()
    swing_leg = p.swing_speed * jit()

    def record(arr, cnt, mask, t):
        if not mask.any():
            return
        bb, ss, kk = np.nonzero(mask)
        c = np.minimum(cnt[bb, ss, kk], K - 1)
        arr[bb, ss, kk, c] = t
        cnt[bb, ss, kk] += 1

    for step in range(n_steps):
        t = step * dt
        in_win = step >= win_start
        # ---------------------------------------------------------------- sensing
        load = None
        sample = in_win and (step % 10 == 0)
        if r.needs_load() or sample:
            load, falling, run = leg_loads(stance, p)
            if sample:
                max_load = np.maximum(max_load, load.max(axis=(1, 2)))
                max_run = np.maximum(max_run, run)
                falling_cnt += falling * 10
        swing = ~stance
        post_swing = np.zeros_like(stance)          # posterior neighbour in swing
        post_swing[..., :-1] = swing[..., 1:]
        # ---------------------------------------------------------------- touch-down
        td_now = swing & (theta >= tmax - 1e-12)
        # ---------------------------------------------------------------- lift-off
        at_pep = stance & (theta <= -tmax + 1e-12)
        trig = np.zeros_like(stance)                 # excitation triggers (lift now)
        if r.E:
            d = pair_dist(theta, p)                  # (B, 2, N-1)
            near = np.zeros_like(stance)
            near[..., :-1] = d < sense
            trig |= stance & near & (post_swing | r.E_any)
        partner_swing = swing[:, ::-1, :]
        # partner "ready": at its PEP, or in swing and (lr_window finite) no further than
        # lr_window above -theta_max, i.e. it has only just lifted off
        just_lifted = swing & (theta <= -tmax + r.lr_window)
        partner_ready = (just_lifted | at_pep)[:, ::-1, :]
        if r.lr_mode == "gate":
            # a leg at its PEP lifts (voluntarily) only when its partner is also at its
            # PEP or already in swing: the leader waits for the lagger
            trig = (trig & ~at_pep) | (trig & at_pep & partner_ready)
        elif r.lr_mode == "contra_excite":
            trig |= stance & partner_swing & (theta <= r.lr_theta)
        elif r.lr_mode == "gate_tail":
            # the gate of mode 'gate', applied to the tail (pacemaker) legs only
            pep_tail = at_pep & is_tail
            trig = trig & ~(pep_tail & ~partner_ready)
        elif r.lr_mode == "load_tail":
            # strictly local: a tail (pacemaker) leg in late stance lifts off when its own
            # load says its partner is in swing; other legs have no LR rule
            trig |= is_tail & stance & (load >= r.lr_load - 1e-9) & (theta <= r.lr_theta)
        elif r.lr_mode in ("contra_pep", "load_pep"):
            sig = partner_swing if r.lr_mode == "contra_pep" else (load >= r.lr_load - 1e-9)
            trig |= at_pep & sig                                 # release from waiting
            trig |= is_tail & stance & sig & (theta <= r.lr_theta)  # pacemakers catch up
        if r.C2:
            post_td = np.full_like(last_td, -np.inf)
            post_td[..., :-1] = last_td[..., 1:]
            trig |= stance & (t - post_td <= r.c2_window) & (theta <= r.c2_theta)
        # natural lift-off at PEP, possibly inhibited
        pep_ok = at_pep.copy()
        if r.W:
            pep_ok &= is_tail
        if r.lr_mode in ("gate", "gate_tail"):
            pep_ok &= partner_ready | ~is_tail if r.lr_mode == "gate_tail" else partner_ready
        if r.C1:
            pep_ok &= ~post_swing
        lift = trig | pep_ok
        if r.U:
            lift &= ~(load > r.u_load + 1e-9)
        # timeout of waiting
        waiting = at_pep & ~lift
        waiting_since = np.where(waiting, np.where(np.isnan(waiting_since), t, waiting_since), np.nan)
        if math.isfinite(r.wait_max):
            timeout = waiting & (t - waiting_since >= r.wait_max)
            lift |= timeout
            waiting &= ~timeout
        if in_win:
            wait_cnt += waiting.sum(axis=(1, 2))
        lift &= stance
        # apply transitions
        record(td, n_td, td_now, t)
        last_td = np.where(td_now, t, last_td)
        record(lo, n_lo, lift, t)
        stance = (stance | td_now) & ~lift
        # ---------------------------------------------------------------- motion
        if r.PS and load is not None:
            ps = push_leg * np.clip(np.maximum(load, 1e-3) ** r.ps_gain, 0.5, 2.0)
        else:
            ps = push_leg
        vel = np.where(stance, -ps, swing_leg)
        new = np.clip(theta + vel * dt, -tmax, tmax)
        # ---------------------------------------------------------------- swing stall (S)
        # a swinging leg closing in on its anterior neighbour (a faster swing, or an
        # anterior leg that is not allowed to lift yet) holds its angle once closer than
        # 2 r + stall_margin: it waits in the air
        if r.S:
            d_new = pair_dist(new, p)
            d_old = pair_dist(theta, p)
            post_sw = ~stance[..., 1:]
            hold = post_sw & (d_new < two_r + r.stall_margin) & (d_new < d_old)
            if hold.any():
                hp = np.zeros_like(stance)
                hp[..., 1:] = hold
                new = np.where(hp, theta, new)
        # ---------------------------------------------------------------- contacts (Y)
        # Tentative step -> exact segment distances; a pair closer than 2 r yields.
        # Iterate because a yielding leg may run into its other neighbour.
        hit_any = np.zeros(prev_hit.shape, bool)
        if r.yield_policy != "none":
            for _it in range(2 * N):
                hit = pair_dist(new, p) < two_r            # (B, 2, N-1) pair k = (k, k+1)
                if not hit.any():
                    break
                hit_any |= hit
                stall = np.zeros_like(stance)
                if r.yield_policy == "direct":
                    # anterior stance leg lifts off early; otherwise both stall
                    y = np.zeros_like(stance)
                    y[..., :-1] = hit & stance[..., :-1]
                    other = hit & ~stance[..., :-1]
                    # anterior already in swing: the posterior's forward swing is what
                    # closes the gap, so the posterior stalls (never both: that deadlocks)
                    stall[..., 1:] |= other
                    record(lo, n_lo, y, t)
                    stance = stance & ~y
                    new = np.where(y, np.clip(theta + swing_leg * dt, -tmax, tmax), new)
                else:
                    # posterior swing leg touches down early; otherwise both stall
                    y = np.zeros_like(stance)
                    y[..., 1:] = hit & ~stance[..., 1:]
                    other = hit & stance[..., 1:]
                    # posterior already in stance: the anterior's backward push closes it
                    stall[..., :-1] |= other
                    record(td, n_td, y, t)
                    last_td = np.where(y, t, last_td)
                    stance = stance | y
                    new = np.where(y, np.clip(theta - push_leg * dt, -tmax, tmax), new)
                new = np.where(stall, theta, new)
            else:
                raise RuntimeError("contact resolution did not converge")
            onset = hit_any & ~prev_hit
            coll[:, min(int(t / T0), n_bins - 1)] += onset.sum(axis=(1, 2))
        else:
            hit_any = pair_dist(new, p) < two_r          # legs pass through: count only
            onset = hit_any & ~prev_hit
            coll[:, min(int(t / T0), n_bins - 1)] += onset.sum(axis=(1, 2))
        prev_hit = hit_any
        theta = new
        if trace_every and step % trace_every == 0:
            traces.append(stance[0].copy())
            th_traces.append(theta[0].copy())
        if in_win:
            stance_steps += stance
    return Result(p, r, n_steps * dt, td, n_td, lo, n_lo, coll, stance_steps,
                  n_steps - win_start, max_load, max_run, falling_cnt, wait_cnt / (2 * N * max(1, n_steps - win_start)),
                  np.array(traces) if traces else None, np.array(th_traces) if th_traces else None)




# --------------------------------------------------------------------------- measures
def _phase_of(t_ref_prev_next, t):
    """Phase in [0, 1) of events t within the cycles defined by the sorted times t_ref."""
    ref = t_ref_prev_next
    if len(ref) < 2:
        return np.zeros(len(t)), np.zeros(len(t), bool)
    i = np.searchsorted(ref, t, side="right")      # ref[i-1] <= t < ref[i]
    ok = (i >= 1) & (i < len(ref))
    i = np.clip(i, 1, len(ref) - 1)
    prev, nxt = ref[i - 1], ref[i]
    ph = (t - prev) / np.where(nxt > prev, nxt - prev, 1.0)
    return ph, ok


def measure(res: Result, R_thr: float = 0.9, window_cycles: float = 2.0,
            last_cycles: float = 8.0, conv_limit: float = 20.0) -> dict:
    """All MODEL.md-8 measures, one value per start (arrays of length B)."""
    p = res.params
    B, _, N, _ = res.td.shape
    t_end = res.t_end
    out = {k: np.full(B, np.nan) for k in
           ("R_last", "lag", "lag_L", "lag_R", "conv_cycles", "lr_abs_med", "period",
            "duty", "freq", "coll_last", "R_L", "R_R")}
    out["success"] = np.zeros(B, bool)
    out["direct"] = np.zeros(B, bool)
    n_bins = res.coll.shape[1]
    for b in range(B):
        tds = [[res.td[b, s, k, :min(res.n_td[b, s, k], res.td.shape[3])] for k in range(N)]
               for s in range(2)]
        # measured period: median touch-down interval of all legs over the last cycles
        T0 = p.nominal_period
        ivs = []
        for s in range(2):
            for k in range(N):
                x = tds[s][k]
                x = x[x >= t_end - last_cycles * T0]
                if len(x) > 1:
                    ivs.append(np.diff(x))
        T = float(np.median(np.concatenate(ivs))) if ivs else T0
        if not np.isfinite(T) or T <= 0:
            T = T0
        out["period"][b] = T
        t_last = t_end - last_cycles * T
        # ipsilateral phases
        ev_t, ev_z = [], []
        Rs, lags = [], []
        for s in range(2):
            tt, zz = [], []
            for k in range(N - 1):
                ref = tds[s][k]
                ph, ok = _phase_of(ref, tds[s][k + 1])
                if len(ph):
                    tt.append(tds[s][k + 1][ok])
                    zz.append(np.exp(2j * np.pi * ph[ok]))
            tt = np.concatenate(tt) if tt else np.zeros(0)
            zz = np.concatenate(zz) if zz else np.zeros(0, complex)
            ev_t.append(tt)
            ev_z.append(zz)
            m = zz[tt >= t_last]
            mz = m.mean() if len(m) else 0j
            Rs.append(abs(mz))
            lags.append(np.angle(mz) / (2 * np.pi) if len(m) else np.nan)
        out["R_L"][b], out["R_R"][b] = Rs
        out["R_last"][b] = min(Rs)
        out["lag_L"][b], out["lag_R"][b] = lags
        out["lag"][b] = np.angle(np.exp(2j * np.pi * lags[0]) + np.exp(2j * np.pi * lags[1])) / (2 * np.pi)
        out["direct"][b] = (lags[0] < 0) and (lags[1] < 0)
        # convergence: sliding windows of window_cycles, ends on a grid of 0.1 cycle
        Wd = window_cycles * T
        ends = np.arange(Wd, t_end + 1e-9, 0.1 * T)
        good = np.ones(len(ends), bool)
        for s in range(2):
            tt, zz = ev_t[s], ev_z[s]
            order = np.argsort(tt)
            tt, zz = tt[order], zz[order]
            cz = np.concatenate([[0], np.cumsum(zz)])
            hi = np.searchsorted(tt, ends, side="left")
            lo_ = np.searchsorted(tt, ends - Wd, side="left")
            n = hi - lo_
            Rw = np.where(n > 0, np.abs(cz[hi] - cz[lo_]) / np.maximum(n, 1), 0.0)
            good &= Rw >= R_thr
        bad_idx = np.nonzero(~good)[0]
        if len(bad_idx) == 0:
            conv = ends[0]
        elif bad_idx[-1] == len(ends) - 1:
            conv = np.inf
        else:
            conv = ends[bad_idx[-1] + 1]
        out["conv_cycles"][b] = conv / T
        out["success"][b] = (out["R_last"][b] >= R_thr) and (conv / T <= conv_limit)
        # left-right phase: right touch-downs within the left leg's cycles, per section
        lr = []
        for k in range(N):
            ph, ok = _phase_of(tds[0][k], tds[1][k])
            sel = ok & (tds[1][k] >= t_last)
            if sel.any():
                d = ph[sel]
                lr.append(np.abs(d - np.round(d)))       # |wrap to (-0.5, 0.5]|
        out["lr_abs_med"][b] = float(np.median(np.concatenate(lr))) if lr else np.nan
        # duty factor and stepping frequency (measuring window of the simulation)
        out["duty"][b] = res.stance_steps[b].mean() / res.win_steps
        win_T = res.win_steps * p.dt
        nt = [np.sum(tds[s][k] >= t_end - win_T) for s in range(2) for k in range(N)]
        out["freq"][b] = np.mean(nt) / win_T
        # collisions per leg per (nominal) cycle over the last cycles
        nb = int(last_cycles)
        full = int(t_end / T0)
        out["coll_last"][b] = res.coll[b, max(0, full - nb):full].sum() / (2 * N) / max(1, min(nb, full))
    out["coll_by_cycle"] = res.coll[:, :int(res.t_end / p.nominal_period)] / (2 * N)
    out["max_load"] = res.max_load
    out["max_run"] = res.max_run
    out["falling"] = res.falling
    out["wait_frac"] = res.wait_frac
    return out


def summary(m: dict) -> dict:
    """Aggregate over starts."""
    conv = m["conv_cycles"]
    fin = conv[np.isfinite(conv)]
    lag = m["lag"]
    return dict(
        n=len(conv),
        success=float(np.mean(m["success"])),
        R_med=float(np.median(m["R_last"])),
        R_min=float(np.min(m["R_last"])),
        conv_med=float(np.sort(conv)[int(math.ceil(0.5 * len(conv))) - 1]),   # nearest rank
        conv_p95=float(np.sort(conv)[int(math.ceil(0.95 * len(conv))) - 1]),  # nearest rank
        direct=float(np.mean(m["direct"])),
        lag_med=float(np.nanmedian(lag)),
        legs_per_wave=float(1 / abs(np.nanmedian(lag))) if np.nanmedian(lag) != 0 else np.inf,
        lr_med=float(np.nanmedian(m["lr_abs_med"])),
        lr_p95=float(np.nanpercentile(m["lr_abs_med"], 95)),
        duty=float(np.mean(m["duty"])),
        freq=float(np.mean(m["freq"])),
        period=float(np.median(m["period"])),
        coll_last=float(np.mean(m["coll_last"])),
        coll_first=float(np.mean(m["coll_by_cycle"][:, 0])),
        max_load=float(np.median(m["max_load"])),
        max_run=float(np.median(m["max_run"])),
        falling=float(np.mean(m["falling"] > 0)),
        wait_frac=float(np.mean(m["wait_frac"])),
    )
