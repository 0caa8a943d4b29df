#include "legs.hpp"

#include "fastmath.hpp"
#include "segments.hpp"
#include "validate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace millipede {

namespace {

constexpr double kSigma[2] = {1.0, -1.0};  // left, right

inline std::size_t leg(int k, int s) { return static_cast<std::size_t>(2 * k + s); }

// (sines, cosines and arc tangents of the legs: fastmath.hpp's, everywhere in this file, so
// that every path computes a leg's geometry with the same numbers)
inline Eigen::Vector3d forward(double psi) {
  double s, c;
  fastmath::sincos(psi, s, c);
  return {c, s, 0.0};
}
inline Eigen::Vector3d leftward(double psi) {
  double s, c;
  fastmath::sincos(psi, s, c);
  return {-s, c, 0.0};
}

inline Eigen::Vector3d hip_of(const LegModel& legs, const BodyState& body, int k, int s) {
  const auto i = static_cast<std::size_t>(k);
  return body.x[i] + (kSigma[s] * legs.half_width) * leftward(body.heading[i]);
}

// Horizontal unit direction of leg (k, s) at angle theta.
inline Eigen::Vector3d leg_direction(const BodyState& body, int k, int s, double theta) {
  const double psi = body.heading[static_cast<std::size_t>(k)];
  double sin_t, cos_t;
  fastmath::sincos(theta, sin_t, cos_t);
  return cos_t * kSigma[s] * leftward(psi) + sin_t * forward(psi);
}

// Angle of the horizontal vector rho (hip -> foot) in the frame of section k, side s.
inline double angle_of(const BodyState& body, int k, int s, const Eigen::Vector3d& rho) {
  const double psi = body.heading[static_cast<std::size_t>(k)];
  return fastmath::atan2(rho.dot(forward(psi)), kSigma[s] * rho.dot(leftward(psi)));
}

inline double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

void plant(const LegModel& legs, const BodyState& body, const GroundModel& ground, int k, int s, LegState& st) {
  const std::size_t j = leg(k, s);
  Eigen::Vector3d a = hip_of(legs, body, k, s) + legs.reach * leg_direction(body, k, s, st.theta[j]);
  a.z() = ground.height_at(a.x(), a.y());
  st.anchor[j] = a;
  st.stance[j] = 1;
  st.wait[j] = 0.0;
  st.slipping[j] = 0;
}

// How deep the capsule (hip-foot, radius r) is in obstacle `id`: r - its axis's smallest
// signed distance (as the leg's contact force takes it) [m]; <= 0: clear.
double leg_intrusion(const ObstacleSet& obstacles, int id, const Eigen::Vector3d& hip, const Eigen::Vector3d& foot,
                     double r) {
  Eigen::Vector3d n;
  return r - obstacles.nearest_along(id, hip, foot, n);
}

// How deep the leg (hip-foot) would be in the deepest of the obstacles ids[0..count) [m];
// 0: clear of them all.
double deepest_intrusion(const ObstacleSet& obstacles, const int* ids, int count, const Eigen::Vector3d& hip,
                         const Eigen::Vector3d& foot, double r) {
  double depth = 0.0;
  for (int c = 0; c < count; ++c) {
    double mid;
    if (obstacles.apart(ids[c], hip, foot, r, mid)) continue;  // it would be < 0
    depth = std::max(depth, leg_intrusion(obstacles, ids[c], hip, foot, r));
  }
  return depth;
}

// The largest t in [0, 1] (bisection, `iterations` halvings) at which depth(t) <= allowed,
// for a move t of a leg that is clear enough at t = 0: how far the move can go without
// taking the leg deeper into an obstacle.
template <class Depth>
double furthest_clear(Depth&& depth, double allowed, int iterations) {
  double lo = 0.0, hi = 1.0;
  for (int it = 0; it < iterations; ++it) {
    const double mid = 0.5 * (lo + hi);
    (depth(mid) > allowed ? hi : lo) = mid;
  }
  return lo;
}

// Angle of a planted leg from its foot, in the section's frame (fwd, lft), clamped to the
// joint's limits.
inline double held_angle(const LegModel& legs, const Eigen::Vector3d& fwd, const Eigen::Vector3d& lft, int s,
                         const Eigen::Vector3d& hip, const Eigen::Vector3d& foot) {
  const Eigen::Vector3d rho = foot - hip;
  const double ahead = rho.x() * fwd.x() + rho.y() * fwd.y();
  const double out = kSigma[s] * (rho.x() * lft.x() + rho.y() * lft.y());
  return std::clamp(fastmath::atan2(ahead, out), -legs.theta_max, legs.theta_max);
}

void release(LegState& st, std::size_t j) {
  st.stance[j] = 0;
  st.wait[j] = 0.0;
  st.slipping[j] = 0;
}

}  // namespace

LegModel LegModel::from_params(const MillipedeParams& p) {
  LegModel m;
  m.enabled = p.legs;
  m.n = p.segments;
  m.half_width = 0.5 * p.body_width;
  const double phi0 = std::asin(p.standing_height / p.leg_length);
  m.reach = p.leg_length * std::cos(phi0);
  m.drop = p.standing_height;
  m.theta_max = p.leg_swing_limit;
  m.push_speed = p.push_speed;
  m.swing_speed = p.swing_speed;
  m.gear_sum = p.push_speed + p.swing_speed;
  m.lift = p.swing_lift;
  m.radius = p.leg_radius;
  m.k_foot = p.foot_stiffness;
  m.c_foot = p.foot_damping;
  m.k_rig = p.leg_rigidity;
  m.c_rig = p.leg_rigidity_damping;
  m.mu = p.foot_friction;
  m.motor_gain = p.motor_gain;
  m.torque_limit = p.motor_torque_limit;
  m.coordination = p.leg_coordination;
  m.yield = p.leg_coordination && p.rule_yield;
  m.early = p.leg_coordination && p.rule_early_liftoff;
  m.wait = p.leg_coordination && p.rule_wait;
  m.pair = p.leg_coordination && p.rule_pair;
  m.swing_stall = p.leg_coordination && p.rule_swing_stall;
  m.retrograde = p.wave == Wave::retrograde;
  m.antiphase = p.pairing == Pairing::antiphase;
  m.sense_distance = 2.0 * p.leg_radius + p.sense_margin;
  m.wait_timeout = p.wait_timeout;
  m.pair_window = p.pair_window;
  m.antiphase_window = p.antiphase_window;
  m.sense_fraction = p.sense_fraction;
  m.heading_link = p.swing_heading_link;
  m.sense_distance_max = 2.0 * p.leg_radius + p.sense_fraction * 2.0 * p.leg_length;
  m.turn_speed = p.turn_speed;
  m.head_limit = p.head_turn_limit;
  m.coulomb = p.foot_slip == FootSlip::coulomb;
  m.midstep = p.rule_timing == RuleTiming::midstep;
  return m;
}

void LegState::resize(int n) {
  const auto m = static_cast<std::size_t>(2 * n);
  theta.assign(m, 0.0);
  stance.assign(m, 1);
  anchor.assign(m, Eigen::Vector3d::Zero());
  wait.assign(m, 0.0);
  slipping.assign(m, 0);
  contact.assign(m, 0);
  collisions.assign(m, 0);
  lift.assign(m, 1.0);
  objective = 0.0;
  backward = 0;
  push_speed = swing_speed = 0.0;
}

void set_gear(const LegModel& legs, double duty, LegState& st, const char* field) {
  if (!(duty >= kMinGear && duty <= kMaxGear)) {
    check::fail(field, "must be a duty factor in [0.2, 0.85]", check::show(duty));
  }
  st.swing_speed = legs.gear_sum * duty;
  st.push_speed = legs.gear_sum * (1.0 - duty);
}

void LegScratch::resize(int n) {
  const auto m = static_cast<std::size_t>(2 * n);
  fwd.assign(static_cast<std::size_t>(n), Eigen::Vector3d::UnitX());
  lft.assign(static_cast<std::size_t>(n), Eigen::Vector3d::UnitY());
  frame_heading.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  hip.assign(m, Eigen::Vector3d::Zero());
  foot.assign(m, Eigen::Vector3d::Zero());
  next_foot.assign(m, Eigen::Vector3d::Zero());
  gap.assign(m, 0.0);
  next_gap.assign(m, 0.0);
  next_stance.assign(m, 0);
  next_theta.assign(m, 0.0);
  next_lift.assign(m, 1.0);
  if (!slip_v0.empty()) resize_slip(n);
  near_ids.clear();
  near_start.assign(static_cast<std::size_t>(n) + 1, 0);
}

void FrameCache::resize(int n) {
  heading.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::quiet_NaN());
  cos_sin.assign(static_cast<std::size_t>(n), Eigen::Vector2d(1.0, 0.0));
}

void LegScratch::resize_slip(int n) {
  const auto m = static_cast<std::size_t>(2 * n);
  slip_a.assign(m, Eigen::Vector2d::Zero());
  slip_B.assign(m, Eigen::Matrix2d::Zero());
  slip_cap.assign(m, 0.0);
  slip_v0.assign(static_cast<std::size_t>(n), Eigen::Vector2d::Zero());
  slip_F.assign(m, Eigen::Vector2d::Zero());
  slip_S.assign(m, Eigen::Matrix2d::Zero());
  slip_law.assign(m, 0);
  slip_terms.assign(m, LegTerms{});
  slip_lanes.assign(m, ReturnLane{});
  slip_lane_leg.assign(m, 0);
}

namespace {

// The return of one foot's force onto the friction cone, in three phases so that many feet's
// Newton solves can run interleaved (friction_return_batch): their divisions and roots are
// long chains, each foot's independent of the others'. One foot alone and a batch give the
// same numbers, bit for bit (the same operations in the same order, lane by lane).

// Phase 1: B's eigen-decomposition, the free directions, the first guess. Returns true when the
// force is known already (inside the cone, or T's free part alone past it): lane.F, slide.
inline bool return_start(ReturnLane& q, const Eigen::Vector2d& T, const Eigen::Matrix2d& B, double cap,
                         Eigen::Vector2d* slide) {
  q.T = T;
  q.cap = cap;
  q.done = true;
  q.known = true;
  if (!(T.squaredNorm() > cap * cap)) {
    q.F = T;
    return true;
  }
  // B = b0 e0 e0^T + b1 e1 e1^T (closed form for a symmetric 2x2)
  const double p = 0.5 * (B(0, 0) + B(1, 1)), qq = 0.5 * (B(0, 0) - B(1, 1)), r = 0.5 * (B(0, 1) + B(1, 0));
  const double rad = std::sqrt(qq * qq + r * r);
  const double b0 = std::max(p + rad, 0.0), b1 = std::max(p - rad, 0.0);
  // the eigenvector of b0: (q + rad, r) or (r, rad - q), whichever is the longer (the same line)
  Eigen::Vector2d e0(1.0, 0.0);
  if (rad > 0.0) {
    e0 = qq >= 0.0 ? Eigen::Vector2d(qq + rad, r) : Eigen::Vector2d(r, rad - qq);
    e0 /= e0.norm();
  }
  const Eigen::Vector2d e1(-e0.y(), e0.x());
  const double t0 = e0.dot(T), t1 = e1.dot(T);
  const double bmax = std::max(b0, b1);
  // a direction B resists less than 1% as much as the other (a motor at its torque limit and a
  // leg at its reach: nothing holds the foot across the leg) is free: T keeps its part there,
  // and the foot is not slid along it (the linearisation would slide it without bound)
  const double tiny = 1e-2 * bmax;
  const bool free0 = !(b0 > tiny), free1 = !(b1 > tiny);
  // what B does not resist keeps its part of T whatever lambda: if that alone exceeds the
  // cap, the force is that part on the cone (and the rest of T is slid off)
  const double n0 = free0 ? t0 : 0.0, n1 = free1 ? t1 : 0.0;
  const double nn2 = n0 * n0 + n1 * n1;
  if (!(cap > 0.0) || nn2 >= cap * cap) {
    const double k = nn2 > 0.0 ? cap / std::sqrt(nn2) : 0.0;
    q.F = (k * n0) * e0 + (k * n1) * e1;
    if (slide) *slide = (free0 ? 0.0 : -t0 / b0) * e0 + (free1 ? 0.0 : -t1 / b1) * e1;
    return true;
  }
  // lambda: 1/|F(lambda)| = 1/cap, F_i = t_i / (1 + lambda b_i); Newton on 1/|F| (nearly
  // linear in lambda) inside a bracket, bisection where a step leaves it
  const double bmin = std::min(free0 ? bmax : b0, free1 ? bmax : b1);
  q.lo = 0.0;
  q.hi = (T.norm() / std::sqrt(cap * cap - nn2)) / bmin;
  // first guess: exact where B is isotropic (b weighted by T's parts)
  const double beff = (t0 * t0 * b0 + t1 * t1 * b1) / (t0 * t0 + t1 * t1);
  q.l = std::clamp((T.norm() / cap - 1.0) / std::max(beff, 1e-300), q.lo, q.hi);
  q.e0 = e0;
  q.e1 = e1;
  q.b0 = b0;
  q.b1 = b1;
  q.t0 = t0;
  q.t1 = t1;
  q.f0 = t0;
  q.f1 = t1;
  q.d0 = 1.0;
  q.d1 = 1.0;
  q.free0 = free0;
  q.free1 = free1;
  q.done = false;
  q.known = false;
  return false;
}

// Phase 2, one Newton step of a lane not done; returns true when it has converged.
inline bool return_iterate(ReturnLane& q) {
  q.d0 = 1.0 / (1.0 + q.l * q.b0);
  q.d1 = 1.0 / (1.0 + q.l * q.b1);
  q.f0 = q.t0 * q.d0;
  q.f1 = q.t1 * q.d1;
  const double f2 = q.f0 * q.f0 + q.f1 * q.f1, fn = std::sqrt(f2);
  const double psi = 1.0 / fn - 1.0 / q.cap;
  if (psi < 0.0) {
    q.lo = q.l;
  } else {
    q.hi = q.l;
  }
  if (std::abs(psi) * q.cap < 1e-12 || q.hi - q.lo <= 1e-15 * q.hi) return true;
  const double dpsi = (q.f0 * q.f0 * q.b0 * q.d0 + q.f1 * q.f1 * q.b1 * q.d1) / (f2 * fn);
  double next = dpsi > 0.0 ? q.l - psi / dpsi : 0.5 * (q.lo + q.hi);
  if (!(next > q.lo && next < q.hi)) next = 0.5 * (q.lo + q.hi);
  q.l = next;
  return false;
}

#if defined(__SSE2__)
// Phase 2 for two lanes at once (SSE2: the two lanes' divisions and roots in one instruction),
// to convergence: return_iterate's arithmetic lane by lane, a lane that has converged frozen
// (its numbers are those of return_iterate run alone, bit for bit).
void return_iterate_pair(ReturnLane& a, ReturnLane& b) {
  const __m128d one = _mm_set1_pd(1.0), half = _mm_set1_pd(0.5), zero = _mm_setzero_pd();
  const __m128d tol = _mm_set1_pd(1e-12), rel = _mm_set1_pd(1e-15);
  const __m128d sign = _mm_set1_pd(-0.0);
  auto pack = [](double x, double y) { return _mm_set_pd(y, x); };
  auto select = [](__m128d mask, __m128d yes, __m128d no) {
    return _mm_or_pd(_mm_and_pd(mask, yes), _mm_andnot_pd(mask, no));
  };
  const __m128d b0 = pack(a.b0, b.b0), b1 = pack(a.b1, b.b1), t0 = pack(a.t0, b.t0), t1 = pack(a.t1, b.t1);
  const __m128d cap = pack(a.cap, b.cap);
  __m128d l = pack(a.l, b.l), lo = pack(a.lo, b.lo), hi = pack(a.hi, b.hi);
  __m128d f0 = pack(a.f0, b.f0), f1 = pack(a.f1, b.f1), d0 = pack(a.d0, b.d0), d1 = pack(a.d1, b.d1);
  __m128d open = _mm_castsi128_pd(_mm_set_epi64x(b.done ? 0 : -1, a.done ? 0 : -1));
  for (int it = 0; it < 60 && _mm_movemask_pd(open) != 0; ++it) {
    const __m128d nd0 = _mm_div_pd(one, _mm_add_pd(one, _mm_mul_pd(l, b0)));
    const __m128d nd1 = _mm_div_pd(one, _mm_add_pd(one, _mm_mul_pd(l, b1)));
    const __m128d nf0 = _mm_mul_pd(t0, nd0), nf1 = _mm_mul_pd(t1, nd1);
    const __m128d f2 = _mm_add_pd(_mm_mul_pd(nf0, nf0), _mm_mul_pd(nf1, nf1));
    const __m128d fn = _mm_sqrt_pd(f2);
    const __m128d psi = _mm_sub_pd(_mm_div_pd(one, fn), _mm_div_pd(one, cap));
    const __m128d below = _mm_cmplt_pd(psi, zero);
    lo = select(_mm_and_pd(open, below), l, lo);
    hi = select(_mm_andnot_pd(below, open), l, hi);
    d0 = select(open, nd0, d0);
    d1 = select(open, nd1, d1);
    f0 = select(open, nf0, f0);
    f1 = select(open, nf1, f1);
    const __m128d abs_psi = _mm_andnot_pd(sign, psi);
    const __m128d done = _mm_or_pd(_mm_cmplt_pd(_mm_mul_pd(abs_psi, cap), tol),
                                   _mm_cmple_pd(_mm_sub_pd(hi, lo), _mm_mul_pd(rel, hi)));
    const __m128d num = _mm_add_pd(_mm_mul_pd(_mm_mul_pd(_mm_mul_pd(nf0, nf0), b0), nd0),
                                   _mm_mul_pd(_mm_mul_pd(_mm_mul_pd(nf1, nf1), b1), nd1));
    const __m128d dpsi = _mm_div_pd(num, _mm_mul_pd(f2, fn));
    const __m128d mid = _mm_mul_pd(half, _mm_add_pd(lo, hi));
    __m128d next = select(_mm_cmpgt_pd(dpsi, zero), _mm_sub_pd(l, _mm_div_pd(psi, dpsi)), mid);
    const __m128d inside = _mm_and_pd(_mm_cmpgt_pd(next, lo), _mm_cmplt_pd(next, hi));
    next = select(inside, next, mid);
    const __m128d step = _mm_andnot_pd(done, open);
    l = select(step, next, l);
    open = step;
  }
  double out[2];
  auto unpack = [&](__m128d v, double& x, double& y) {
    _mm_storeu_pd(out, v);
    x = out[0];
    y = out[1];
  };
  unpack(l, a.l, b.l);
  unpack(lo, a.lo, b.lo);
  unpack(hi, a.hi, b.hi);
  unpack(f0, a.f0, b.f0);
  unpack(f1, a.f1, b.f1);
  unpack(d0, a.d0, b.d0);
  unpack(d1, a.d1, b.d1);
  a.done = b.done = true;
}
#endif

// Phase 2 for many lanes (friction_return_impl's arithmetic, lane by lane): two lanes at a
// time where the machine has SSE2, the rest interleaved within each Newton step.
void solve_lanes(ReturnLane* lanes, int count) {
  int first = 0;
#if defined(__SSE2__)
  for (; first + 1 < count; first += 2) return_iterate_pair(lanes[first], lanes[first + 1]);
#endif
  for (int it = 0; it < 60; ++it) {
    bool open = false;
    for (int q = first; q < count; ++q) {
      ReturnLane& lane = lanes[q];
      if (lane.done) continue;
      lane.done = return_iterate(lane);
      open = open || !lane.done;
    }
    if (!open) break;
  }
}

// Phase 3: the force on the cone, and what was asked of it (interior, slide, tangent).
inline Eigen::Vector2d return_finish(const ReturnLane& q, Eigen::Matrix2d* tangent, Eigen::Vector2d* slide,
                                     bool* interior) {
  Eigen::Vector2d F = q.f0 * q.e0 + q.f1 * q.e1;
  F *= q.cap / F.norm();  // on the cone, to rounding
  if (interior) *interior = !q.free0 && !q.free1;  // (B invertible)
  // B^+ (F - T) = -lambda F along the directions B resists, nothing along a free one
  if (slide) *slide = (-q.l) * ((q.free0 ? 0.0 : q.e0.dot(F)) * q.e0 + (q.free1 ? 0.0 : q.e1.dot(F)) * q.e1);
  if (tangent) {
    // dF/dT = A - (A B F)(F^T A) / (F^T A B F), A = (I + lambda B)^-1; dF/d(dv) = -(dF/dT) B = -S,
    // S = A B - u u^T / (F . u), u = A B F: symmetric, positive semi-definite
    const Eigen::Matrix2d AB = (q.b0 * q.d0) * (q.e0 * q.e0.transpose()) + (q.b1 * q.d1) * (q.e1 * q.e1.transpose());
    const Eigen::Vector2d u = AB * F;
    const double fu = F.dot(u);
    *tangent = fu > 0.0 ? Eigen::Matrix2d(AB - (u * u.transpose()) / fu) : AB;
  }
  return F;
}

// friction_return with the slide rate too: B^+ (F - T) [m/s] (B^+ the pseudo-inverse: a
// direction B does not resist is not slid along).
Eigen::Vector2d friction_return_impl(const Eigen::Vector2d& T, const Eigen::Matrix2d& B, double cap,
                                     Eigen::Matrix2d* tangent, Eigen::Vector2d* slide, bool* interior = nullptr) {
  if (tangent) tangent->setZero();
  if (slide) slide->setZero();
  if (interior) *interior = false;
  ReturnLane q;
  if (return_start(q, T, B, cap, slide)) return q.F;
  for (int it = 0; it < 60; ++it) {
    if (return_iterate(q)) break;
  }
  return return_finish(q, tangent, slide, interior);
}

}  // namespace

Eigen::Vector2d friction_return(const Eigen::Vector2d& T, const Eigen::Matrix2d& B, double cap,
                                Eigen::Matrix2d* tangent) {
  return friction_return_impl(T, B, cap, tangent, nullptr);
}

void friction_return_batch(int count, const Eigen::Vector2d* T, const Eigen::Matrix2d* B, const double* cap,
                           Eigen::Vector2d* F, Eigen::Matrix2d* tangent, ReturnLane* lanes) {
  for (int q = 0; q < count; ++q) return_start(lanes[q], T[q], B[q], cap[q], nullptr);
  solve_lanes(lanes, count);
  for (int q = 0; q < count; ++q) {
    tangent[q].setZero();
    F[q] = lanes[q].known ? lanes[q].F : return_finish(lanes[q], &tangent[q], nullptr, nullptr);
  }
}

namespace {

// The distance of two segments, in 2D or 3D (segments.hpp).
template <class V>
inline double segment_distance_impl(const V& p0, const V& p1, const V& q0, const V& q1) {
  const V d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  double s, t;
  closest_segment_params(d1, d2, r, s, t);
  return (r + s * d1 - t * d2).norm();
}

}  // namespace

double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
  return segment_distance_impl(p0, p1, q0, q1);
}

double segment_distance(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                        const Eigen::Vector2d& q1) {
  return segment_distance_impl(p0, p1, q0, q1);
}

double leg_gap(const Eigen::Vector3d& hip_a, const Eigen::Vector3d& foot_a, const Eigen::Vector3d& hip_b,
               const Eigen::Vector3d& foot_b) {
  return segment_distance_impl<Eigen::Vector2d>(hip_a.head<2>(), foot_a.head<2>(), hip_b.head<2>(), foot_b.head<2>());
}

void leg_segment(const LegModel& legs, const BodyState& body, const LegState& state, const GroundModel& ground,
                 int k, int s, Eigen::Vector3d& hip, Eigen::Vector3d& foot) {
  const std::size_t j = leg(k, s);
  hip = hip_of(legs, body, k, s);
  if (state.stance[j]) {
    foot = state.anchor[j];
  } else {
    foot = hip + legs.reach * leg_direction(body, k, s, state.theta[j]);
    foot.z() = std::max(hip.z() - legs.drop, ground.height_at(foot.x(), foot.y())) + state.lift[j] * legs.lift;
  }
}

void init_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, Rng* rng, LegState& st) {
  st.resize(legs.n);
  st.objective = body.heading.empty() ? 0.0 : body.heading[0];
  st.push_speed = legs.push_speed;
  st.swing_speed = legs.swing_speed;
  if (!legs.enabled) return;
  for (int k = 0; k < legs.n; ++k) {
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      if (rng) {
        st.theta[j] = rng->uniform(-legs.theta_max, legs.theta_max);
        st.stance[j] = rng->uniform() < 0.5 ? 1 : 0;
      }
      if (st.stance[j]) {
        plant(legs, body, ground, k, s, st);
      } else {
        release(st, j);
      }
    }
  }
}

namespace {

// Section frames and hips of the state at the start of the step, into the scratch.
void frames_and_hips(const LegModel& legs, const BodyState& body, LegScratch& sc, FrameCache* frames) {
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    // a section's frame is kept while its heading does not change (most sections have a
    // foot planted): the same heading gives the same numbers, whichever body's scratch or
    // cache they are read from
    if (!(body.heading[i] == sc.frame_heading[i])) {
      double sn, c;
      if (frames && body.heading[i] == frames->heading[i]) {
        c = frames->cos_sin[i].x();
        sn = frames->cos_sin[i].y();
      } else {
        fastmath::sincos(body.heading[i], sn, c);
        if (frames) {
          frames->heading[i] = body.heading[i];
          frames->cos_sin[i] = Eigen::Vector2d(c, sn);
        }
      }
      sc.fwd[i] = Eigen::Vector3d(c, sn, 0.0);
      sc.lft[i] = Eigen::Vector3d(-sn, c, 0.0);
      sc.frame_heading[i] = body.heading[i];
    }
    for (int s = 0; s < 2; ++s) sc.hip[leg(k, s)] = body.x[i] + (kSigma[s] * legs.half_width) * sc.lft[i];
  }
}

// Foot of a leg at angle theta, planted (on the ground along the leg) or lifted.
inline Eigen::Vector3d foot_at(const LegModel& legs, const LegScratch& sc, int k, int s, double theta, bool planted,
                               double lift, const GroundModel& ground) {
  const auto i = static_cast<std::size_t>(k);
  const std::size_t j = leg(k, s);
  double sin_t, cos_t;
  fastmath::sincos(theta, sin_t, cos_t);
  Eigen::Vector3d f = sc.hip[j] + legs.reach * (cos_t * kSigma[s] * sc.lft[i] + sin_t * sc.fwd[i]);
  const double h = ground.height_at(f.x(), f.y());
  f.z() = planted ? h : std::max(sc.hip[j].z() - legs.drop, h) + lift * legs.lift;
  return f;
}

// Sorts the body's near obstacles by section: those whose bounding box comes within the
// reach of section k's legs (hip offset, leg reach and radius, and what the node travels
// in the step, in the horizontal plane) go in section k's list.
void sort_obstacles_by_section(const LegModel& legs, const BodyState& body, double dt, const ObstacleSet& obstacles,
                               const std::vector<int>& near, LegScratch& sc) {
  sc.near_ids.clear();  // (grow-only: past the longest lists so far, no allocation)
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& x = body.x[i];
    const double reach = legs.half_width + legs.reach + legs.radius + dt * body.v[i].norm() + 1e-3;
    const Eigen::Vector3d lo(x.x() - reach, x.y() - reach, -1e300), hi(x.x() + reach, x.y() + reach, 1e300);
    sc.near_start[i] = static_cast<int>(sc.near_ids.size());
    for (int id : near) {
      if (obstacles.near_capsule(id, lo, hi, 0.0)) sc.near_ids.push_back(id);
    }
  }
  sc.near_start[static_cast<std::size_t>(legs.n)] = static_cast<int>(sc.near_ids.size());
}

}  // namespace

void coordinate_legs(const LegModel& legs, const BodyState& body, const GroundModel& ground, double dt,
                     const ObstacleSet& obstacles, const std::vector<int>& near, LegState& st, LegScratch& sc,
                     FrameCache* frames) {
  if (!legs.enabled) return;
  const int n = legs.n;
  // geometry at the start of the step
  frames_and_hips(legs, body, sc, frames);
  for (int k = 0; k < n; ++k)
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      sc.foot[j] = st.stance[j] ? st.anchor[j] : foot_at(legs, sc, k, s, st.theta[j], false, st.lift[j], ground);
    }
  for (int k = 0; k + 1 < n; ++k)
    for (int s = 0; s < 2; ++s) {
      const std::size_t a = leg(k, s), b = leg(k + 1, s);
      sc.gap[a] = leg_gap(sc.hip[a], sc.foot[a], sc.hip[b], sc.foot[b]);
    }
  // walking backward mirrors the cycle and the rules: dir = -1 swings the legs back and
  // pushes forward, and the "posterior" neighbour of a leg is its anterior one
  const double dir = st.backward ? -1.0 : 1.0;
  const int behind = st.backward ? -1 : 1;
  const double rear = -legs.theta_max + 1e-9;
  auto at_rear = [&](std::size_t j) { return st.stance[j] && dir * st.theta[j] <= rear; };
  // How far leg j is through its cycle, from its lift-off (0) to its next one (1), as its
  // state and angle say at the gear's speeds (a swing takes 2 theta_max / swing_speed, a
  // stance 2 theta_max / push_speed): what rule P compares (no clock: it is read off the leg).
  const double t_swing = 2.0 * legs.theta_max / legs.swing_speed;
  const double cycle = t_swing + 2.0 * legs.theta_max / legs.push_speed;
  auto progress = [&](std::size_t j) {
    const double a = dir * st.theta[j];
    const double t = st.stance[j] ? t_swing + (legs.theta_max - a) / legs.push_speed : (a + legs.theta_max) / legs.swing_speed;
    return std::clamp(t / cycle, 0.0, 1.0);
  };
  // rule P: may leg j, at its rear limit, lift off as far as its partner is concerned?
  // in_phase: the partner is at its rear limit too, or swinging and at most pair_window on
  // (just lifted; pair_window 0.6 takes any swing of a gear with a duty of 0.4 or more);
  // antiphase: the partner is more than half a cycle on, by antiphase_window (so that each
  // leg waits for the other: the cycle stretches a little and the offset settles at one half);
  // of two antiphase legs both waiting at their rear limits, the one that has waited longer
  // (the left one if equal) goes
  auto partner_ready = [&](std::size_t j, std::size_t partner) {
    if (!legs.pair) return true;
    if (!legs.antiphase) return at_rear(partner) || (!st.stance[partner] && progress(partner) <= legs.pair_window);
    if (at_rear(partner)) return st.wait[j] > st.wait[partner] || (st.wait[j] == st.wait[partner] && j % 2 == 0);
    return progress(partner) >= 0.5 + legs.antiphase_window;
  };
  // rule_timing midstep: the touch-down at the front limit and rule E judged half a step on,
  // the swinging leg turned on by half_swing (0 with "start": the state at the start of the step)
  const double half_swing = legs.midstep ? 0.5 * legs.swing_speed * dt : 0.0;
  // the gap of the pair of legs (k_swing, s) and (k_other, s) with the first turned on by
  // half_swing (its foot as lifted as it is)
  auto gap_half_on = [&](int k_swing, int k_other, int s) {
    const std::size_t m = leg(k_swing, s), o = leg(k_other, s);
    const double angle = dir * std::min(dir * st.theta[m] + half_swing, legs.theta_max);
    const Eigen::Vector3d foot = foot_at(legs, sc, k_swing, s, angle, false, st.lift[m], ground);
    return k_swing < k_other ? leg_gap(sc.hip[m], foot, sc.hip[o], sc.foot[o])
                             : leg_gap(sc.hip[o], sc.foot[o], sc.hip[m], foot);
  };
  // the swinging leg (k_swing, s) within `distance` of (k_other, s): now or, midstep, half a
  // step on (looked at only for a pair whose gap its foot can close in half a step: a foot
  // moves at most reach half_swing then)
  auto senses = [&](int k_swing, int k_other, int s, double distance) {
    const double gap = sc.gap[leg(std::min(k_swing, k_other), s)];
    if (gap < distance) return true;
    return legs.midstep && gap < distance + legs.reach * half_swing && gap_half_on(k_swing, k_other, s) < distance;
  };
  // midstep: a planted leg within half a step's swing of its front limit (at angle theta)
  // cannot make way by lifting off: lifted, it would touch down again at once where it is (the
  // touch-down below), over and over while its neighbour closes in. Rule E leaves it planted,
  // and rule Y stops the posterior leg that would touch down beside it instead
  auto at_front = [&](double theta) { return legs.midstep && dir * theta >= legs.theta_max - half_swing; };
  // retrograde: the leg ahead (a, swinging) has swung clear of leg j (at its rear limit): their
  // feet are farther apart than their hips by sense_margin
  const double margin = legs.sense_distance - 2.0 * legs.radius;
  auto swung_clear = [&](std::size_t a, std::size_t j) {
    return (sc.foot[a] - sc.foot[j]).head<2>().norm() >= (sc.hip[a] - sc.hip[j]).head<2>().norm() + margin;
  };

  // decisions, all from the state at the start of the step (synchronous update)
  for (int k = 0; k < n; ++k) {
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s), partner = leg(k, 1 - s);
      sc.next_stance[j] = st.stance[j];
      sc.next_theta[j] = st.theta[j];
      sc.next_lift[j] = 1.0;  // a lowered swinging foot rises again unless that is into an obstacle
      const int post = k + behind, ant = k - behind;
      const bool has_posterior = post >= 0 && post < n, has_anterior = ant >= 0 && ant < n;
      if (!st.stance[j]) {
        // swing: forward at swing_speed; touch down at the front limit. Retrograde, rule E
        // anticipates Y: a swinging leg touches down where it is when the planted leg ahead
        // of it comes within the sense distance. Midstep: a leg that reaches its front limit
        // within the first half of the step touches down now, put at the limit
        if (dir * st.theta[j] >= legs.theta_max - half_swing) {
          sc.next_stance[j] = 1;
          if (legs.midstep) sc.next_theta[j] = dir * legs.theta_max;
        } else if (legs.retrograde && legs.early && has_anterior && st.stance[leg(ant, s)] &&
                   senses(k, ant, s, legs.sense_distance)) {
          sc.next_stance[j] = 1;
        } else {
          sc.next_theta[j] = dir * std::min(dir * st.theta[j] + legs.swing_speed * dt, legs.theta_max);
        }
        continue;
      }
      const bool timed_out = st.wait[j] >= legs.wait_timeout;
      if (legs.retrograde) {
        // the head's legs pace; a leg at its rear limit waits (W) until the leg ahead swings clear
        if (at_rear(j)) {
          const bool released = legs.wait && has_anterior ? !st.stance[leg(ant, s)] && swung_clear(leg(ant, s), j) : true;
          if ((released && partner_ready(j, partner)) || timed_out) sc.next_stance[j] = 0;
        }
        continue;
      }
      // rule E: the swinging posterior neighbour has closed sense_fraction of the way from
      // where the pair would be side by side (the posterior at this leg's angle: the gap the
      // hips' actual spacing and headings leave) to contact
      // (sense_fraction 0: within the fixed sense distance 2 leg_radius + sense_margin)
      bool early = false;
      if (legs.early && has_posterior && !st.stance[leg(post, s)]) {
        const double gap = sc.gap[leg(std::min(k, post), s)];
        if (legs.sense_fraction == 0.0) {
          early = senses(post, k, s, legs.sense_distance);
        } else if (gap < legs.sense_distance_max + legs.reach * half_swing) {
          const Eigen::Vector3d beside = foot_at(legs, sc, post, s, st.theta[j], false, 1.0, ground);
          const double parallel = leg_gap(sc.hip[j], sc.foot[j], sc.hip[leg(post, s)], beside);
          early = senses(post, k, s, 2.0 * legs.radius + legs.sense_fraction * std::max(parallel - 2.0 * legs.radius, 0.0));
        }
      }
      if (at_rear(j)) {
        const bool released = legs.wait && has_posterior ? early : true;
        if ((released && partner_ready(j, partner)) || timed_out) sc.next_stance[j] = 0;
      } else if (early && !at_front(st.theta[j])) {
        sc.next_stance[j] = 0;
      }
    }
  }
  // the feet after the step, as decided so far (planted feet stay where they are)
  auto tentative = [&](int k, int s) {
    const std::size_t j = leg(k, s);
    if (sc.next_stance[j] && st.stance[j]) return st.anchor[j];
    return foot_at(legs, sc, k, s, sc.next_theta[j], sc.next_stance[j] != 0, sc.next_lift[j], ground);
  };
  for (int k = 0; k < n; ++k)
    for (int s = 0; s < 2; ++s) sc.next_foot[leg(k, s)] = tentative(k, s);
  // distance of each pair after the step; a pair of two legs that stay planted keeps its gap
  auto next_gap = [&](int k, int s) {
    const std::size_t a = leg(k, s), b = leg(k + 1, s);
    const bool unchanged = st.stance[a] && sc.next_stance[a] && st.stance[b] && sc.next_stance[b];
    sc.next_gap[a] = unchanged ? sc.gap[a] : leg_gap(sc.hip[a], sc.next_foot[a], sc.hip[b], sc.next_foot[b]);
  };
  for (int k = 0; k + 1 < n; ++k)
    for (int s = 0; s < 2; ++s) next_gap(k, s);
  // the gaps of the two pairs leg (k, s) is in, after its decision changed
  auto regap = [&](int k, int s) {
    if (k > 0) next_gap(k - 1, s);
    if (k + 1 < n) next_gap(k, s);
  };
  // rule S: a swinging leg does not close in on the swinging leg ahead of it nearer than the
  // sense distance: it holds its angle (pairs taken from the front back, so that a stall
  // passes on to the legs behind in the same step)
  if (legs.swing_stall) {
    for (int i = 0; i + 1 < n; ++i) {
      const int k = st.backward ? n - 2 - i : i;
      const int ka = st.backward ? k + 1 : k, kb = st.backward ? k : k + 1;
      for (int s = 0; s < 2; ++s) {
        const std::size_t pair = leg(k, s), a = leg(ka, s), b = leg(kb, s);
        if (sc.next_stance[a] || st.stance[a] || sc.next_stance[b] || st.stance[b]) continue;
        if (sc.next_theta[b] == st.theta[b]) continue;
        if (!(sc.next_gap[pair] < legs.sense_distance && sc.next_gap[pair] < sc.gap[pair])) continue;
        sc.next_theta[b] = st.theta[b];
        sc.next_foot[b] = tentative(kb, s);
        regap(kb, s);
      }
    }
  }
  // rule Y: no leg moves into its neighbour. Direct: the anterior leg of a pair that would
  // touch lifts off if planted (its lift clears the way), but for one at its front limit
  // under midstep (at_front), beside which a posterior leg touching down stays up; else the
  // posterior one stalls. Retrograde: the posterior leg touches down where it is if swinging;
  // else the anterior planted one lifts off.
  if (legs.yield) {
    for (int pass = 0; pass < 4; ++pass) {
      bool changed = false;
      for (int k = 0; k + 1 < n; ++k) {
        for (int s = 0; s < 2; ++s) {
          // a move into contact; or, for a pair that was already in contact after the last
          // step (a turn of the body can press legs together and hold them so), a move that
          // presses it deeper: moves that leave such a contact alone or open it are let be,
          // so that legs pressed together can come apart instead of freezing
          const std::size_t pair = leg(k, s);
          if (sc.next_gap[pair] >= 2 * legs.radius) continue;
          if (st.contact[pair] && sc.next_gap[pair] >= sc.gap[pair]) continue;
          // anterior and posterior in the direction of walking
          const int ka = st.backward ? k + 1 : k, kb = st.backward ? k : k + 1;
          const std::size_t a = leg(ka, s), b = leg(kb, s);
          if (legs.retrograde && !sc.next_stance[b] && !st.stance[b]) {
            sc.next_stance[b] = 1;  // the posterior swinging leg yields: touch-down
            sc.next_theta[b] = st.theta[b];
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          } else if (sc.next_stance[a] && at_front(sc.next_theta[a]) && sc.next_stance[b] && !st.stance[b]) {
            sc.next_stance[b] = 0;  // midstep: the anterior leg at its front limit stays; the posterior stays up
            sc.next_theta[b] = st.theta[b];
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          } else if (sc.next_stance[a]) {
            sc.next_stance[a] = 0;  // the anterior planted leg yields: lift-off
            sc.next_foot[a] = tentative(ka, s);
            regap(ka, s);
            changed = true;
          } else if (!sc.next_stance[b] && sc.next_theta[b] != st.theta[b]) {
            sc.next_theta[b] = st.theta[b];  // the posterior swinging leg stalls
            sc.next_foot[b] = tentative(kb, s);
            regap(kb, s);
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
  }
  // obstacles: no leg enters one
  if (near.empty()) {
    sc.clear_near();
  } else {
    sort_obstacles_by_section(legs, body, dt, obstacles, near, sc);
    auto blocked = [&](std::size_t j) {
      int count = 0;
      const int* ids = sc.section_near(static_cast<int>(j / 2), count);
      for (int c = 0; c < count; ++c) {
        if (obstacles.segment_within(ids[c], sc.hip[j], sc.next_foot[j], legs.radius)) return true;
      }
      return false;
    };
    // how deep leg j's capsule would be in the section's obstacles with this foot (<= 0: clear)
    auto deepest = [&](std::size_t j, const Eigen::Vector3d& foot) {
      int count = 0;
      const int* ids = sc.section_near(static_cast<int>(j / 2), count);
      return deepest_intrusion(obstacles, ids, count, sc.hip[j], foot, legs.radius);
    };
    for (int k = 0; k < n; ++k) {
      for (int s = 0; s < 2; ++s) {
        const std::size_t j = leg(k, s);
        if (!blocked(j)) continue;
        if (st.stance[j]) {
          // planted: pushed into the obstacle by the body (it stays planted so far), it lifts
          // off; lifted by a rule, its lifted leg would touch. Either way it stays planted
          // if the lifted leg would go deeper in (its foot rising into an overhang) than the
          // planted one is: lifting must not carry a leg into an obstacle
          sc.next_stance[j] = 0;
          sc.next_foot[j] = tentative(k, s);
          const double planted = deepest(j, st.anchor[j]);
          if (deepest(j, sc.next_foot[j]) > planted) {
            // it lifts only as high as it can (bisection on the lift); if even a foot that
            // skims the ground would go deeper, it stays planted
            sc.next_lift[j] = 0.0;
            sc.next_foot[j] = tentative(k, s);
            if (deepest(j, sc.next_foot[j]) > planted) {
              sc.next_stance[j] = 1;
              sc.next_lift[j] = 1.0;
            } else {
              sc.next_lift[j] = furthest_clear(
                  [&](double lift) {
                    sc.next_lift[j] = lift;
                    return deepest(j, tentative(k, s));
                  },
                  planted, 8);
            }
          }
        } else if (sc.next_stance[j]) {
          sc.next_stance[j] = 0;  // its foot would come down inside: it stays up, as low as it was, where it was
          sc.next_lift[j] = st.lift[j];
          sc.next_theta[j] = st.theta[j];
        } else {
          // a lowered foot rising into it stays as low as it was
          if (sc.next_lift[j] != st.lift[j]) {
            sc.next_lift[j] = st.lift[j];
            sc.next_foot[j] = tentative(k, s);
            if (!blocked(j)) {
              regap(k, s);
              continue;
            }
          }
          // swinging into it: stall; if the body carries it in even so, retreat, or, if
          // retreating does not get it out (at its rear limit, or the obstacle behind),
          // turn whichever way leaves it least deep (a section wedged between obstacles)
          sc.next_theta[j] = st.theta[j];
          sc.next_foot[j] = tentative(k, s);
          if (blocked(j)) {
            const double stalled = deepest(j, sc.next_foot[j]);
            sc.next_theta[j] = dir * std::max(dir * st.theta[j] - legs.swing_speed * dt, -legs.theta_max);
            const double back = deepest(j, tentative(k, s));
            if (back > 0.0) {
              const double back_theta = sc.next_theta[j];
              sc.next_theta[j] = dir * std::min(dir * st.theta[j] + legs.swing_speed * dt, legs.theta_max);
              const double ahead = deepest(j, tentative(k, s));
              if (!(ahead < back && ahead < stalled)) sc.next_theta[j] = back < stalled ? back_theta : st.theta[j];
            }
          }
        }
        sc.next_foot[j] = tentative(k, s);
        regap(k, s);
      }
    }
  }
  // apply
  for (int k = 0; k < n; ++k) {
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      const bool was = st.stance[j] != 0, now = sc.next_stance[j] != 0;
      st.theta[j] = sc.next_theta[j];
      st.lift[j] = now ? 1.0 : sc.next_lift[j];
      if (!was && now) {
        st.anchor[j] = sc.next_foot[j];  // planted where the foot came down
        st.stance[j] = 1;
        st.wait[j] = 0.0;
        st.slipping[j] = 0;
      } else if (was && !now) {
        release(st, j);
      } else if (now && dir * st.theta[j] <= rear) {
        st.wait[j] += dt;
      }
    }
  }
  // contact onsets (counted with or without coordination)
  for (int k = 0; k + 1 < n; ++k) {
    for (int s = 0; s < 2; ++s) {
      const std::size_t a = leg(k, s), b = leg(k + 1, s);
      const bool touching = sc.next_gap[a] < 2 * legs.radius;
      if (touching && !st.contact[a]) {
        ++st.collisions[a];
        ++st.collisions[b];
      }
      st.contact[a] = touching ? 1 : 0;
    }
  }
}

#if defined(__GNUC__)
#define LEGS_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define LEGS_ALWAYS_INLINE inline
#endif

namespace {

// One planted leg's support, rigidity and motor (add_leg_loads): the loads before friction.
LEGS_ALWAYS_INLINE void leg_terms(const LegModel& legs, double dt, bool is_explicit, const LegScratch& sc,
                                     const LegState& st, std::size_t i, std::size_t j, const Eigen::Vector3d& v,
                                     const Eigen::Vector2d& vh, double vz_free, LegTerms& t) {
  const Eigen::Vector3d& hip = sc.hip[j];
  // support: the rigid leg's foot is `drop` below the hip
  const double depth = st.anchor[j].z() + legs.drop - hip.z();
  const double fz = legs.k_foot * depth - legs.c_foot * v.z();
  t.support = is_explicit ? depth > 0.0 && fz > 0.0 : depth - dt * vz_free > 0.0;
  t.Fz = 0.0;
  t.normal = 0.0;
  if (t.support) {
    t.Fz = fz;
    t.normal = std::max(fz, 0.0);
  }
  // rigidity: hip held at reach r0 from the foot, horizontally
  const Eigen::Vector2d rho = hip.head<2>() - st.anchor[j].head<2>();
  const double r2 = rho.squaredNorm();
  t.planar = r2 > 1e-24;
  if (!t.planar) return;
  const double r = std::sqrt(r2), inv_r = 1.0 / r;
  const Eigen::Vector2d rhat = rho * inv_r;
  const Eigen::Matrix2d RR = rhat * rhat.transpose();
  t.H = -(legs.k_rig * (r - legs.reach) + legs.c_rig * vh.dot(rhat)) * rhat;
  // the rigidity's stiffness: k_rig along rho, k_rig (1 - r0 / r) across it (clamped)
  const double transverse = std::max(0.0, 1.0 - legs.reach * inv_r);
  t.Kh = (legs.k_rig * (1.0 - transverse)) * RR;
  t.Kh.diagonal().array() += legs.k_rig * transverse;
  t.Ch = legs.c_rig * RR;
  // motor: along the sweep e_t (horizontal, perpendicular to rho, forward-pointing)
  Eigen::Vector2d et(-rhat.y(), rhat.x());
  if (et.x() * sc.fwd[i].x() + et.y() * sc.fwd[i].y() < 0.0) et = -et;
  // at the joint limit: hold (walking backward, the motor pushes the other way)
  const double dir = st.backward ? -1.0 : 1.0;
  const bool holding = dir * st.theta[j] <= -legs.theta_max + 1e-9;
  const double target = holding ? 0.0 : dir * legs.push_speed * r;
  const double limit = legs.torque_limit * inv_r;
  const double ft = legs.motor_gain * (target - vh.dot(et));
  if (std::abs(ft) <= limit) {
    t.H += ft * et;
    t.Ch += legs.motor_gain * (et * et.transpose());
  } else {
    t.H += std::copysign(limit, ft) * et;
  }
}

// The node's vertical speed at the end of the step under the loads so far (implicit support:
// a planted foot pushes only if the leg is still compressed then).
inline double free_vz(const BodyModel& model, const Loads& loads, const Eigen::Vector3d& v, double dt, std::size_t i) {
  return v.z() + dt * loads.f[i].z() / model.mass[i];
}

// The sums of a section's planted legs: their forces on the node, their Jacobians as one
// block (a 2x2 horizontal part and a zz entry), in the legs' order.
struct SectionSum {
  Eigen::Matrix2d Kxy = Eigen::Matrix2d::Zero(), Cxy = Eigen::Matrix2d::Zero();
  double kzz = 0.0, czz = 0.0;
  bool any = false;

  LEGS_ALWAYS_INLINE void add(const LegModel& legs, const LegTerms& t, Eigen::Vector3d& f) {
    any = true;
    if (t.support) {
      kzz += legs.k_foot;
      czz += legs.c_foot;
    }
    if (!t.planar) {
      f.z() += t.Fz;
      return;
    }
    f += Eigen::Vector3d(t.H.x(), t.H.y(), t.Fz);
    Kxy += t.Kh;
    Cxy += t.Ch;
  }
  LEGS_ALWAYS_INLINE void into(Loads& loads, int k) const {
    if (!any) return;
    Eigen::Matrix3d K = Eigen::Matrix3d::Zero(), C = Eigen::Matrix3d::Zero();
    K.topLeftCorner<2, 2>() = Kxy;
    C.topLeftCorner<2, 2>() = Cxy;
    K(2, 2) = kzz;
    C(2, 2) = czz;
    loads.add_jacobian(k, K, C);
  }
};

// foot_slip "coulomb": the stuck force at the end of the step, as linearised, is
// F(dv) = a - B dv (dv: the node's horizontal change of velocity); update_planted_legs takes
// the foot's stick or slip from it. A foot that ended the last step sliding slides on: its
// force is the return of F onto the cone, with its consistent tangent. In three passes: the
// legs' terms; the sliding feet's returns, interleaved (each a chain of divisions and roots,
// independent of the others'); the sums, leg by leg in the order of the one-pass law.
void add_leg_loads_coulomb(const LegModel& legs, const BodyModel& model, const BodyState& body, double dt,
                           bool is_explicit, LegScratch& sc, LegState& st, Loads& loads) {
  int lanes = 0;
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& v = body.v[i];
    const Eigen::Vector2d vh = v.head<2>();
    const double vz_free = free_vz(model, loads, v, dt, i);
    sc.slip_v0[i] = vh;
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      const bool slid = st.slipping[j] != 0;  // the foot ended the last step sliding
      st.slipping[j] = 0;
      sc.slip_a[j].setZero();  // (a foot with no horizontal force below holds)
      sc.slip_B[j].setZero();
      sc.slip_cap[j] = 0.0;
      if (!st.stance[j]) continue;
      LegTerms& t = sc.slip_terms[j];
      leg_terms(legs, dt, is_explicit, sc, st, i, j, v, vh, vz_free, t);
      if (!t.planar) continue;
      const double cap = legs.mu * t.normal;
      const Eigen::Vector2d a = t.H - dt * (t.Kh * vh);
      const Eigen::Matrix2d B = dt * t.Kh + t.Ch;
      sc.slip_a[j] = a;
      sc.slip_B[j] = B;
      sc.slip_cap[j] = cap;
      sc.slip_law[j] = 0;
      if (slid && a.squaredNorm() > cap * cap) {
        ReturnLane& q = sc.slip_lanes[static_cast<std::size_t>(lanes)];
        sc.slip_lane_leg[static_cast<std::size_t>(lanes)] = static_cast<int>(j);
        ++lanes;
        return_start(q, a, B, cap, nullptr);
      }
    }
  }
  solve_lanes(sc.slip_lanes.data(), lanes);
  for (int q = 0; q < lanes; ++q) {
    const ReturnLane& lane = sc.slip_lanes[static_cast<std::size_t>(q)];
    const auto j = static_cast<std::size_t>(sc.slip_lane_leg[static_cast<std::size_t>(q)]);
    LegTerms& t = sc.slip_terms[j];
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    bool interior = false;
    t.H = lane.known ? lane.F : return_finish(lane, &S, nullptr, &interior);  // (known: S = 0, not interior)
    t.Kh.setZero();
    t.Ch = S;
    st.slipping[j] = 1;
    sc.slip_F[j] = t.H;
    sc.slip_S[j] = S;
    sc.slip_law[j] = interior ? 1 : 2;
  }
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    SectionSum sum;
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      if (st.stance[j]) sum.add(legs, sc.slip_terms[j], loads.f[i]);
    }
    sum.into(loads, k);
  }
}

}  // namespace

void add_leg_loads(const LegModel& legs, const BodyModel& model, const BodyState& body, double dt,
                   bool is_explicit, LegScratch& sc, LegState& st, Loads& loads) {
  if (!legs.enabled) return;
  sc.slip_loads = legs.coulomb;
  if (legs.coulomb) {
    add_leg_loads_coulomb(legs, model, body, dt, is_explicit, sc, st, loads);
    return;
  }
  // The support acts along z alone, the rigidity and the motor in the horizontal plane: the
  // section's Jacobian is a 2x2 horizontal block and a zz entry, summed over its legs.
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& v = body.v[i];
    const Eigen::Vector2d vh = v.head<2>();
    SectionSum sum;
    const double vz_free = free_vz(model, loads, v, dt, i);
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      st.slipping[j] = 0;
      if (!st.stance[j]) continue;
      LegTerms t;
      leg_terms(legs, dt, is_explicit, sc, st, i, j, v, vh, vz_free, t);
      if (t.planar) {
        // friction at the foot: the massless leg passes on H; past mu N the foot slips: the
        // stuck force scaled by the frozen factor cap / |H| < 1, and so its Jacobian
        // (symmetric, positive semi-definite: the slip stays implicit)
        const double cap = legs.mu * t.normal;
        const double h2 = t.H.squaredNorm();
        if (h2 > cap * cap) {
          const double scale = cap / std::sqrt(h2);
          t.H *= scale;
          t.Kh *= scale;
          t.Ch *= scale;
          st.slipping[j] = 1;
        }
      }
      sum.add(legs, t, loads.f[i]);
    }
    sum.into(loads, k);
  }
}

void update_legs_after_step(const LegModel& legs, const BodyModel& model, double dt, const GroundModel& ground,
                            const ObstacleSet& obstacles, LegScratch& sc,
                            BodyState& body, LegState& st) {
  update_planted_legs(legs, dt, ground, obstacles, sc, body, st);
  turn_sections(legs, dt, ground, obstacles, sc, body, st);
  (void)model;
}

void update_planted_legs(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                         LegScratch& sc, const BodyState& body, LegState& st) {
  if (!legs.enabled) return;
  const int n = legs.n;
  struct ClearSlipLoads {
    LegScratch& sc;
    ~ClearSlipLoads() { sc.slip_loads = false; }
  } clear_slip_loads{sc};
  // planted legs: the angle follows the body over the foot; a slipping foot slides so that
  // the leg turns at its motor's speed (or stays at the joint limit). Headings have not
  // changed yet in this step: the frames of the scratch still hold.
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      if (!st.stance[j]) continue;
      const Eigen::Vector3d hip = body.x[i] + (kSigma[s] * legs.half_width) * sc.lft[i];
      bool slips = st.slipping[j] != 0;
      Eigen::Vector3d slid;
      double theta = 0.0;
      if (legs.coulomb && !sc.slip_loads) {
        slips = false;  // no loads in this step (no ground): the foot has held
        st.slipping[j] = 0;
      } else if (legs.coulomb) {
        // the foot's force at the end of the step: inside the cone it has held; outside, it
        // slides by dt B^+ (F - T) so that its force is F, T's return onto the cone
        const Eigen::Vector2d dv = body.v[i].head<2>() - sc.slip_v0[i];
        const Eigen::Vector2d T = sc.slip_a[j] - sc.slip_B[j] * dv;
        slips = T.squaredNorm() > sc.slip_cap[j] * sc.slip_cap[j];
        // the force the solve took for a foot that slid on (slip_law 1, 2: the return, F - S dv)
        const bool returned = sc.slip_law[j] != 0;
        Eigen::Vector2d F = returned ? Eigen::Vector2d(sc.slip_F[j] - sc.slip_S[j] * dv) : T;
        // a foot that slid on in the step whose stuck trial at the end points against that
        // force: its slide reversed, so it came to rest within the step; it ends the step
        // held, and takes the stuck law in the next (the return, linearised at the step's
        // start, cannot stop a slide: feet whose friction impulse in a step outgrows their
        // node's speed, mu N dt / m, would flip it every step). Under bdf2 T is not the
        // solve's end-of-step force, and the rule is not applied
        if (slips && sc.slip_euler && returned && T.dot(F) < 0.0) slips = false;
        st.slipping[j] = slips ? 1 : 0;
        if (slips) {
          Eigen::Vector2d rate;
          if (sc.slip_law[j] == 1) {
            // sliding on: the force the solve took, on the cone; the slide B^-1 (F - T)
            const double fn = F.norm();
            if (fn > 0.0) F *= sc.slip_cap[j] / fn;
            rate = sc.slip_B[j].inverse() * (F - T);
          } else {
            friction_return_impl(T, sc.slip_B[j], sc.slip_cap[j], nullptr, &rate);
          }
          slid = st.anchor[j];
          const double far = dt * rate.norm();  // (a foot slides at most the leg's reach in a step)
          if (far > legs.reach) rate *= legs.reach / far;
          slid.x() += dt * rate.x();
          slid.y() += dt * rate.y();
          slid.z() = ground.height_at(slid.x(), slid.y());
          theta = held_angle(legs, sc.fwd[i], sc.lft[i], s, hip, slid);
        }
      } else if (slips) {
        const double dir = st.backward ? -1.0 : 1.0;
        theta = dir * std::max(dir * st.theta[j] - legs.push_speed * dt, -legs.theta_max);
        double sin_t, cos_t;
        fastmath::sincos(theta, sin_t, cos_t);
        slid = hip + legs.reach * (cos_t * kSigma[s] * sc.lft[i] + sin_t * sc.fwd[i]);
        slid.z() = ground.height_at(slid.x(), slid.y());  // it slides on the ground
      }
      if (slips) {
        // a foot does not slide its leg into an obstacle (or deeper into one): it slides
        // as far as it can (bisection on the slide; lifting it instead could raise the foot
        // into an overhang), and the leg's angle follows the foot as for a held one
        int count = 0;
        const int* ids = sc.section_near(k, count);
        const double slid_depth = count > 0 ? deepest_intrusion(obstacles, ids, count, hip, slid, legs.radius) : 0.0;
        if (slid_depth > 0.0) {
          const double allowed = deepest_intrusion(obstacles, ids, count, hip, st.anchor[j], legs.radius);
          if (slid_depth > allowed) {
            const Eigen::Vector3d from = st.anchor[j];
            auto along = [&](double t) {  // the foot a fraction t of the way, on the ground
              Eigen::Vector3d f = from + t * (slid - from);
              f.z() = ground.height_at(f.x(), f.y());
              return f;
            };
            const double t = furthest_clear(
                [&](double u) { return deepest_intrusion(obstacles, ids, count, hip, along(u), legs.radius); },
                allowed, 12);
            st.anchor[j] = along(t);
            st.theta[j] = held_angle(legs, sc.fwd[i], sc.lft[i], s, hip, st.anchor[j]);
            continue;
          }
        }
        st.theta[j] = theta;
        st.anchor[j] = slid;
      } else {
        st.theta[j] = held_angle(legs, sc.fwd[i], sc.lft[i], s, hip, st.anchor[j]);
      }
    }
  }
}

void turn_sections(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                   const LegScratch& sc, BodyState& body, const LegState& st) {
  if (!legs.enabled) return;
  const int n = legs.n;
  // headings: sections with both legs in swing follow their front link (or, with
  // heading_link < 1, part of the way from the heading of the section ahead to it); the head turns toward its
  // objective (the angles of the swinging legs are relative to the heading). From the tail
  // forward, so that a section reads the heading its anterior neighbour had at the start
  // of the stage (synchronous: no update order leaks along the body).
  for (int k = n - 1; k >= 0; --k) {
    const auto i = static_cast<std::size_t>(k);
    if (st.stance[leg(k, 0)] || st.stance[leg(k, 1)]) continue;
    double heading = body.heading[i];
    if (k == 0) {
      const double remaining = wrap(st.objective - body.heading[0]);
      double turn = std::clamp(remaining, -legs.turn_speed * dt, legs.turn_speed * dt);
      // the head turns at most head_turn_limit off its neck (the link to section 1); a head
      // that the body has swung past the limit (it cannot turn while a foot is planted)
      // turns back within it, at turn_speed, as soon as it can
      const Eigen::Vector3d neck = body.x[0] - body.x[1];
      if (n > 1 && legs.head_limit > 0.0 && (neck.x() != 0.0 || neck.y() != 0.0)) {
        const double axis = fastmath::atan2(neck.y(), neck.x());
        const double now = wrap(body.heading[0] - axis), next = wrap(body.heading[0] + turn - axis);
        if (std::abs(next) > legs.head_limit) {
          const double allowed = std::clamp(next, -legs.head_limit, legs.head_limit);
          turn = std::clamp(allowed - now, -legs.turn_speed * dt, legs.turn_speed * dt);
        }
      }
      heading = wrap(body.heading[0] + turn);
    } else {
      const Eigen::Vector3d d = body.x[i - 1] - body.x[i];
      if (d.x() != 0.0 || d.y() != 0.0) heading = fastmath::atan2(d.y(), d.x());
      if (legs.heading_link < 1.0) {  // part of the way from the anterior's heading to the link's
        const double ahead = body.heading[i - 1];
        heading = wrap(ahead + legs.heading_link * wrap(heading - ahead));
      }
    }
    if (heading == body.heading[i]) continue;
    bool clear = true;
    // no section swings a leg into an obstacle by turning: a turn that would bring a leg
    // into contact, or deeper into one it touches, is not made (a leg already touching may
    // turn away from it)
    int count = 0;
    const int* ids = sc.section_near(k, count);
    if (count > 0) {
      const double old = body.heading[i];
      for (int s = 0; s < 2 && clear; ++s) {
        Eigen::Vector3d hip, foot;
        body.heading[i] = heading;
        leg_segment(legs, body, st, ground, k, s, hip, foot);
        for (int c = 0; c < count; ++c) {
          const int id = ids[c];
          if (!obstacles.segment_within(id, hip, foot, legs.radius)) continue;
          Eigen::Vector3d hip0, foot0;
          body.heading[i] = old;
          leg_segment(legs, body, st, ground, k, s, hip0, foot0);
          if (leg_intrusion(obstacles, id, hip, foot, legs.radius) >
              std::max(leg_intrusion(obstacles, id, hip0, foot0, legs.radius), 0.0)) {
            clear = false;
            break;
          }
          body.heading[i] = heading;
        }
      }
      body.heading[i] = old;
    }
    if (clear) body.heading[i] = heading;
  }
}

}  // namespace millipede
