#include "mechanics/native/leg_loads.hpp"

#include <algorithm>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geometry/legs.hpp"

namespace millipede {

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
    const __m128d done =
        _mm_or_pd(_mm_cmplt_pd(_mm_mul_pd(abs_psi, cap), tol), _mm_cmple_pd(_mm_sub_pd(hi, lo), _mm_mul_pd(rel, hi)));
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
                           bool is_explicit, const LegScratch& sc, SlipScratch& sl, LegState& st, Loads& loads) {
  int lanes = 0;
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Eigen::Vector3d& v = body.v[i];
    const Eigen::Vector2d vh = v.head<2>();
    const double vz_free = free_vz(model, loads, v, dt, i);
    sl.slip_v0[i] = vh;
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      const bool slid = st.slipping[j] != 0;  // the foot ended the last step sliding
      st.slipping[j] = 0;
      sl.slip_a[j].setZero();  // (a foot with no horizontal force below holds)
      sl.slip_B[j].setZero();
      sl.slip_cap[j] = 0.0;
      if (!st.stance[j]) continue;
      LegTerms& t = sl.slip_terms[j];
      leg_terms(legs, dt, is_explicit, sc, st, i, j, v, vh, vz_free, t);
      if (!t.planar) continue;
      const double cap = legs.mu * t.normal;
      const Eigen::Vector2d a = t.H - dt * (t.Kh * vh);
      const Eigen::Matrix2d B = dt * t.Kh + t.Ch;
      sl.slip_a[j] = a;
      sl.slip_B[j] = B;
      sl.slip_cap[j] = cap;
      sl.slip_law[j] = 0;
      if (slid && a.squaredNorm() > cap * cap) {
        ReturnLane& q = sl.slip_lanes[static_cast<std::size_t>(lanes)];
        sl.slip_lane_leg[static_cast<std::size_t>(lanes)] = static_cast<int>(j);
        ++lanes;
        return_start(q, a, B, cap, nullptr);
      }
    }
  }
  solve_lanes(sl.slip_lanes.data(), lanes);
  for (int q = 0; q < lanes; ++q) {
    const ReturnLane& lane = sl.slip_lanes[static_cast<std::size_t>(q)];
    const auto j = static_cast<std::size_t>(sl.slip_lane_leg[static_cast<std::size_t>(q)]);
    LegTerms& t = sl.slip_terms[j];
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    bool interior = false;
    t.H = lane.known ? lane.F : return_finish(lane, &S, nullptr, &interior);  // (known: S = 0, not interior)
    t.Kh.setZero();
    t.Ch = S;
    st.slipping[j] = 1;
    sl.slip_F[j] = t.H;
    sl.slip_S[j] = S;
    sl.slip_law[j] = interior ? 1 : 2;
  }
  for (int k = 0; k < legs.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    SectionSum sum;
    for (int s = 0; s < 2; ++s) {
      const std::size_t j = leg(k, s);
      if (st.stance[j]) sum.add(legs, sl.slip_terms[j], loads.f[i]);
    }
    sum.into(loads, k);
  }
}

}  // namespace

void add_leg_loads(const LegModel& legs, const BodyModel& model, const BodyState& body, double dt, bool is_explicit,
                   const LegScratch& sc, SlipScratch& sl, LegState& st, Loads& loads) {
  if (!legs.enabled) return;
  sl.slip_loads = legs.coulomb;
  if (legs.coulomb) {
    add_leg_loads_coulomb(legs, model, body, dt, is_explicit, sc, sl, st, loads);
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

void update_planted_legs(const LegModel& legs, double dt, const GroundModel& ground, const ObstacleSet& obstacles,
                         const LegScratch& sc, SlipScratch& sl, const BodyState& body, LegState& st) {
  if (!legs.enabled) return;
  const int n = legs.n;
  struct ClearSlipLoads {
    SlipScratch& sl;
    ~ClearSlipLoads() { sl.slip_loads = false; }
  } clear_slip_loads{sl};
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
      if (legs.coulomb && !sl.slip_loads) {
        slips = false;  // no loads in this step (no ground): the foot has held
        st.slipping[j] = 0;
      } else if (legs.coulomb) {
        // the foot's force at the end of the step: inside the cone it has held; outside, it
        // slides by dt B^+ (F - T) so that its force is F, T's return onto the cone
        const Eigen::Vector2d dv = body.v[i].head<2>() - sl.slip_v0[i];
        const Eigen::Vector2d T = sl.slip_a[j] - sl.slip_B[j] * dv;
        slips = T.squaredNorm() > sl.slip_cap[j] * sl.slip_cap[j];
        // the force the solve took for a foot that slid on (slip_law 1, 2: the return, F - S dv)
        const bool returned = sl.slip_law[j] != 0;
        Eigen::Vector2d F = returned ? Eigen::Vector2d(sl.slip_F[j] - sl.slip_S[j] * dv) : T;
        // a foot that slid on in the step whose stuck trial at the end points against that
        // force: its slide reversed, so it came to rest within the step; it ends the step
        // held, and takes the stuck law in the next (the return, linearised at the step's
        // start, cannot stop a slide: feet whose friction impulse in a step outgrows their
        // node's speed, mu N dt / m, would flip it every step). Under bdf2 T is not the
        // solve's end-of-step force, and the rule is not applied
        if (slips && sl.slip_euler && returned && T.dot(F) < 0.0) slips = false;
        st.slipping[j] = slips ? 1 : 0;
        if (slips) {
          Eigen::Vector2d rate;
          if (sl.slip_law[j] == 1) {
            // sliding on: the force the solve took, on the cone; the slide B^-1 (F - T)
            const double fn = F.norm();
            if (fn > 0.0) F *= sl.slip_cap[j] / fn;
            rate = sl.slip_B[j].inverse() * (F - T);
          } else {
            friction_return_impl(T, sl.slip_B[j], sl.slip_cap[j], nullptr, &rate);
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
                [&](double u) { return deepest_intrusion(obstacles, ids, count, hip, along(u), legs.radius); }, allowed,
                12);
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

void SlipScratch::resize(int n) {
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

}  // namespace millipede
