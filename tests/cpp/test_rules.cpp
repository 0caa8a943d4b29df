// The coordination rules one by one (docs/gait.md, "The rules"), each on a hand-made leg
// configuration whose decision the rule alone determines: coordinate_legs is called once on
// a straight 3-section body and the decision it took for the leg under test is asserted,
// beside a control configuration that differs only in what the rule reads. (The statistical
// gait tests, test_gait.py, check what the rules make together.)
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include "geometry/obstacles.hpp"
#include "mechanics/native/contacts.hpp"
#include "mechanics/native/leg_loads.hpp"
#include "rules/legs.hpp"

using namespace millipede;

namespace {

constexpr int kLeft = 0, kRight = 1;

// A straight body of n sections along -x (head at the origin, heading +x), at its standing
// height on a flat ground at z = 0, every leg planted at angle 0; no obstacle.
struct Rig {
  MillipedeParams p;
  LegModel legs;
  BodyState body;
  LegState st;
  LegScratch sc;
  GroundModel ground;
  ObstacleSet obstacles;
  std::vector<int> near;
  double dt = 2e-3;

  explicit Rig(int n = 3) {
    p.segments = n;
    legs = LegModel::from_params(p);
    legs.shift_rate = 0.0;  // set_gear at once: the rules in a gear (the shift: its own test below)
    body.resize(n);
    for (int k = 0; k < n; ++k) body.x[static_cast<std::size_t>(k)] = {-k * p.segment_length, 0.0, p.standing_height};
    sc.resize(n);
    init_legs(legs, body, ground, nullptr, st);
  }
  static std::size_t j(int k, int s) { return static_cast<std::size_t>(2 * k + s); }
  // Leg (k, s) at angle theta, planted (its foot on the ground under the leg's end) or
  // swinging.
  void set(int k, int s, double theta, bool planted) {
    const std::size_t i = j(k, s);
    st.theta[i] = theta;
    st.stance[i] = 0;
    st.wait[i] = 0.0;
    st.lift[i] = 1.0;
    st.contact[i] = 0;
    if (planted) {
      Eigen::Vector3d hip, foot;
      leg_segment(legs, body, st, ground, k, s, hip, foot);
      foot.z() = 0.0;
      st.anchor[i] = foot;
      st.stance[i] = 1;
    }
  }
  // Distance between the axes of legs (k, s) and (k + 1, s) now [m].
  double gap(int k, int s) const {
    Eigen::Vector3d ha, fa, hb, fb;
    leg_segment(legs, body, st, ground, k, s, ha, fa);
    leg_segment(legs, body, st, ground, k + 1, s, hb, fb);
    return leg_gap(ha, fa, hb, fb);
  }
  void decide() { coordinate_legs(legs, body, ground, dt, obstacles, near, st, sc); }
  bool planted(int k, int s) const { return st.stance[j(k, s)] != 0; }
  double theta(int k, int s) const { return st.theta[j(k, s)]; }
};

// The angle in [lo, hi] of leg (k_moving, s) (the other legs as they are) at which the gap
// of the pair (k, s)-(k + 1, s) is `target`, by bisection; the gap must be monotone in it.
double angle_for_gap(Rig& r, int k, int k_moving, int s, bool planted, double lo, double hi, double target) {
  auto gap_at = [&](double th) {
    r.set(k_moving, s, th, planted);
    return r.gap(k, s);
  };
  const bool rising = gap_at(hi) > gap_at(lo);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((gap_at(mid) > target) == rising ? hi : lo) = mid;
  }
  const double th = 0.5 * (lo + hi);
  r.set(k_moving, s, th, planted);
  return th;
}

// Whether rule E lifts leg (1, left), planted with section 1's legs at -theta_max / 2, when
// its posterior neighbour (2, left), swinging, is `gap` from it.
bool early_lift_at(Rig& r, double gap) {
  for (int side = 0; side < 2; ++side) r.set(1, side, -0.5 * r.legs.theta_max, true);
  angle_for_gap(r, 1, 2, kLeft, false, -r.legs.theta_max, r.legs.theta_max, gap);
  r.decide();
  return !r.planted(1, kLeft);
}

// Sections 1 and 2 with both legs planted at their rear limit (parallel pairs, 9.4 mm
// apart: out of E's range, and no contact), but leg (2, s) if !posterior_planted.
void at_rear(Rig& r, int s, bool posterior_planted) {
  const double rear = -r.legs.theta_max;
  for (int side = 0; side < 2; ++side) {
    r.set(1, side, rear, true);
    if (side != s || posterior_planted) r.set(2, side, rear, true);
  }
}

}  // namespace

TEST_CASE("rig: legs planted at angle 0 are a body length apart, farther than E senses", "[rules]") {
  Rig r;
  REQUIRE(r.legs.sense_distance == Approx(2 * r.p.leg_radius + r.p.sense_margin));
  for (int s = 0; s < 2; ++s) CHECK(r.gap(0, s) == Approx(r.p.segment_length).epsilon(1e-12));
  r.decide();  // nothing to decide: every leg planted mid-stroke
  for (int k = 0; k < 3; ++k)
    for (int s = 0; s < 2; ++s) {
      CHECK(r.planted(k, s));
      CHECK(r.theta(k, s) == 0.0);
    }
}

TEST_CASE("swing: a swinging leg turns forward at swing_speed and touches down at the front limit", "[rules]") {
  Rig r;
  r.set(1, kLeft, 0.1, false);
  r.set(2, kRight, r.legs.theta_max, false);
  r.decide();
  CHECK(!r.planted(1, kLeft));
  CHECK(r.theta(1, kLeft) == Approx(0.1 + r.p.swing_speed * r.dt).epsilon(1e-14));
  REQUIRE(r.planted(2, kRight));
  CHECK(r.theta(2, kRight) == r.legs.theta_max);
  // planted where the leg's end was, on the ground
  Eigen::Vector3d hip, foot;
  leg_segment(r.legs, r.body, r.st, r.ground, 2, kRight, hip, foot);
  CHECK(foot.z() == 0.0);
  CHECK((foot.head<2>() -
         (hip.head<2>() + r.legs.reach * Eigen::Vector2d(std::sin(r.legs.theta_max), -std::cos(r.legs.theta_max))))
            .norm() < 1e-9);
  // walking backward the cycle is mirrored: a swing goes backward, touching down at -theta_max
  Rig b;
  b.st.backward = 1;
  b.set(1, kLeft, 0.1, false);
  b.set(0, kLeft, -b.legs.theta_max, false);
  b.decide();
  CHECK(b.theta(1, kLeft) == Approx(0.1 - b.p.swing_speed * b.dt).epsilon(1e-14));
  CHECK(b.planted(0, kLeft));
}

TEST_CASE("rule E: a planted leg lifts off when its posterior neighbour swings within sense distance", "[rules]") {
  const double target = 0.004;  // between 2 leg_radius (1 mm) and the sense distance (7 mm)
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    // posterior (2, s) swinging, its foot 4 mm from the planted leg (1, s)
    Rig r;
    REQUIRE(target < r.legs.sense_distance - 1e-3);
    angle_for_gap(r, 1, 2, s, false, 0.0, r.legs.theta_max, target);
    REQUIRE(r.gap(1, s) == Approx(target).margin(1e-9));
    REQUIRE(r.gap(0, s) > r.legs.sense_distance);
    r.decide();
    CHECK(!r.planted(1, s));  // E
    CHECK(r.planted(0, s));
    CHECK(r.theta(1, s) == 0.0);  // lifted where it was
    // the same neighbour, planted: nothing to anticipate
    Rig c;
    angle_for_gap(c, 1, 2, s, true, 0.0, c.legs.theta_max, target);
    c.decide();
    CHECK(c.planted(1, s));
    // the same configuration with rule E off
    Rig off;
    off.legs.early = false;
    angle_for_gap(off, 1, 2, s, false, 0.0, off.legs.theta_max, target);
    off.decide();
    CHECK(off.planted(1, s));
  }
}

TEST_CASE("rule E reads the posterior neighbour, not the anterior one", "[rules]") {
  const double target = 0.004;
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    // the anterior neighbour (0, s) swinging 4 mm from the planted leg (1, s), whose
    // posterior neighbour (2, s) is planted a body length away: (1, s) does not lift
    Rig r;
    angle_for_gap(r, 0, 0, s, false, -r.legs.theta_max, 0.0, target);
    REQUIRE(r.gap(0, s) == Approx(target).margin(1e-9));
    REQUIRE(r.gap(1, s) > r.legs.sense_distance);
    r.decide();
    CHECK(r.planted(1, s));
    CHECK(r.planted(2, s));
    // walking backward the posterior neighbour is the anterior one: now (1, s) lifts off
    Rig b;
    b.st.backward = 1;
    angle_for_gap(b, 0, 0, s, false, -b.legs.theta_max, 0.0, target);
    b.decide();
    CHECK(!b.planted(1, s));
    // and backward, a swinging leg behind it (2, s) is not read
    Rig bb;
    bb.st.backward = 1;
    angle_for_gap(bb, 1, 2, s, false, 0.0, bb.legs.theta_max, target);
    REQUIRE(bb.gap(1, s) == Approx(target).margin(1e-9));
    bb.decide();
    CHECK(bb.planted(1, s));
  }
}

TEST_CASE("rule W: a planted leg at its rear limit waits for E (E, the timeout or being the tail release it)",
          "[rules]") {
  const double target = 0.004;
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    // (1, s) and its partner at the rear limit, the posterior neighbour parallel to it (at
    // its rear limit too, 9.4 mm away: out of E's range): (1, s) waits
    Rig r;
    const double rear = -r.legs.theta_max;
    at_rear(r, s, true);
    REQUIRE(r.gap(1, s) > r.legs.sense_distance);
    r.decide();
    CHECK(r.planted(1, s));
    CHECK(r.st.wait[Rig::j(1, s)] == Approx(r.dt).epsilon(1e-12));
    r.decide();
    CHECK(r.planted(1, s));
    CHECK(r.st.wait[Rig::j(1, s)] == Approx(2 * r.dt).epsilon(1e-12));
    // the tail's legs (section 2) have no posterior neighbour: they do not wait
    CHECK(!r.planted(2, s));

    // released by E: the posterior neighbour swings within sense distance
    Rig e;
    at_rear(e, s, false);
    angle_for_gap(e, 1, 2, s, false, rear, e.legs.theta_max, target);
    REQUIRE(e.gap(1, s) == Approx(target).margin(1e-9));
    e.decide();
    CHECK(!e.planted(1, s));

    // released by the timeout
    Rig t;
    at_rear(t, s, true);
    t.st.wait[Rig::j(1, s)] = t.legs.wait_timeout;
    t.decide();
    CHECK(!t.planted(1, s));

    // without rule W the same leg lifts off at once
    Rig off;
    off.legs.wait = false;
    at_rear(off, s, true);
    off.decide();
    CHECK(!off.planted(1, s));
  }
}

TEST_CASE("rule P: a leg at its rear limit lifts off only when its partner is at its rear limit or swinging",
          "[rules]") {
  const double target = 0.004;
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    const int other = 1 - s;
    for (int partner = 0; partner < 4; ++partner) {
      INFO("partner case " << partner);
      Rig r;
      const double rear = -r.legs.theta_max;
      r.set(1, s, rear, true);
      if (partner == 0) r.set(1, other, 0.0, true);  // planted mid-stroke: hold
      if (partner == 1) {  // at its rear limit too (its posterior neighbour parallel to it)
        r.set(1, other, rear, true);
        r.set(2, other, rear, true);
      }
      if (partner == 2) r.set(1, other, 0.0, false);  // swinging
      if (partner == 3) {                              // rule P off: the partner is not read
        r.legs.pair = false;
        r.set(1, other, 0.0, true);
      }
      // released by E (the posterior neighbour swinging near): only P can hold it
      angle_for_gap(r, 1, 2, s, false, rear, r.legs.theta_max, target);
      r.decide();
      CHECK(r.planted(1, s) == (partner == 0));
    }
  }
}

TEST_CASE("rule P, pair_lift: a leg lifting off early takes its planted partner along (slow gears)", "[rules]") {
  const double target = 0.004;  // within E's sense distance
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    const int other = 1 - s;
    // leg (1, s) lifts by E (its posterior neighbour swinging 4 mm away); its partner (1,
    // other) is planted mid-stroke, its own posterior neighbour planted (no E of its own)
    auto run = [&](auto&& configure, double partner_theta) {
      Rig r;
      configure(r);
      r.set(1, other, partner_theta, true);
      angle_for_gap(r, 1, 2, s, false, 0.0, r.legs.theta_max, target);
      r.decide();
      REQUIRE(!r.planted(1, s));
      return r.planted(1, other);
    };
    CHECK_FALSE(run([](Rig&) {}, 0.0));                                 // the pair lifts together
    CHECK(run([](Rig& r) { r.legs.pair_lift = false; }, 0.0));         // the partner stays
    CHECK(run([](Rig& r) { r.legs.pair = false; }, 0.0));              // rule P off
    CHECK(run([](Rig&) {}, Rig().legs.theta_max));                      // at its front limit: stays
    CHECK(run(
        [](Rig& r) {
          set_gear(r.legs, 0.6, r.st, "gear");
          follow_gear(r.legs, r.st, r.body);
          REQUIRE(r.legs.gear_blend > 0.0);
        },
        0.0));  // a fast gear: each leg on its own
    CHECK(run([](Rig& r) { r.legs.antiphase = true; }, 0.0));          // antiphase pairs do not
  }
}

TEST_CASE("rule Y: a move into contact makes the anterior planted leg lift off and stalls the swinging one",
          "[rules]") {
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    // (2, s) swinging toward the planted (1, s): after its step of swing_speed dt the gap
    // would be 0.9 mm, in contact (2 leg_radius = 1 mm); now it is more than that. Rule E is off, so that
    // the lift-off is Y's.
    Rig r;
    r.legs.early = false;
    const double touch = 2 * r.p.leg_radius;
    const double step = r.p.swing_speed * r.dt;
    const double th = angle_for_gap(r, 1, 2, s, false, 0.0, r.legs.theta_max, touch - 1e-4) - step;
    r.set(2, s, th, false);
    REQUIRE(r.gap(1, s) > touch);
    r.decide();
    CHECK(!r.planted(1, s));            // the anterior planted leg yields
    CHECK(r.theta(2, s) == th);         // the posterior swinging one stalls: no contact
    CHECK(r.st.contact[Rig::j(1, s)] == 0);
    CHECK(r.st.collisions[Rig::j(1, s)] == 0);
    // without Y the legs run into each other: a contact onset is counted on both
    Rig off;
    off.legs.early = false;
    off.legs.yield = false;
    off.set(2, s, th, false);
    off.decide();
    CHECK(off.planted(1, s));
    CHECK(off.theta(2, s) == Approx(th + step).epsilon(1e-14));
    CHECK(off.st.contact[Rig::j(1, s)] == 1);
    CHECK(off.st.collisions[Rig::j(1, s)] == 1);
    CHECK(off.st.collisions[Rig::j(2, s)] == 1);
  }
}

TEST_CASE("rule P, antiphase: a leg at its rear limit waits until its partner is past half its cycle", "[rules]") {
  // the tail (section 2: no posterior neighbour, so only P holds it) at its rear limit; its
  // partner's progress reaches 1/2 + antiphase_window, at the default gear (swing 1/4 of
  // the cycle), planted at theta_max - 2 theta_max (0.55 - 0.25) / 0.75 = +0.2 theta_max
  const double threshold = 0.2 * 0.3490658503988659;
  for (int s = 0; s < 2; ++s) {
    for (double partner : {0.5 * 0.349, threshold + 0.02, threshold - 0.02, -0.3}) {
      INFO("side " << s << ", partner planted at " << partner);
      Rig r;
      r.legs.antiphase = true;
      r.set(2, s, -r.legs.theta_max, true);
      r.set(2, 1 - s, partner, true);
      r.decide();
      CHECK(r.planted(2, s) == (partner > threshold));
    }
    // both at the rear limit: the one that has waited longer goes
    Rig r;
    r.legs.antiphase = true;
    r.set(2, s, -r.legs.theta_max, true);
    r.set(2, 1 - s, -r.legs.theta_max, true);
    r.st.wait[Rig::j(2, s)] = 0.2;
    r.st.wait[Rig::j(2, 1 - s)] = 0.1;
    r.decide();
    CHECK(!r.planted(2, s));
    CHECK(r.planted(2, 1 - s));
  }
}

TEST_CASE("retrograde: the posterior swinging leg yields by touching down, the head paces", "[rules]") {
  for (int s = 0; s < 2; ++s) {
    INFO("side " << s);
    // section 1 planted at 0, its posterior neighbour swinging toward it: direct, the
    // anterior (1) lifts off (E, at 4 mm); retrograde, the posterior (2) touches down where it is
    for (bool retro : {false, true}) {
      Rig r;
      r.legs.retrograde = retro;
      r.set(1, s, 0.0, true);
      r.set(1, 1 - s, 0.0, true);
      const double th = angle_for_gap(r, 1, 2, s, false, 0.0, r.legs.theta_max, 0.004);
      r.decide();
      CHECK(r.planted(1, s) == retro);
      CHECK(r.planted(2, s) == retro);
      if (retro) CHECK(r.theta(2, s) == th);  // down where it was
    }
    // the head's legs pace: at their rear limit with nothing ahead they lift; a leg behind
    // a planted leg waits (W) until that one swings clear
    Rig r;
    r.legs.retrograde = true;
    for (int k = 0; k < 3; ++k) {
      for (int side = 0; side < 2; ++side) r.set(k, side, -r.legs.theta_max, true);
    }
    r.decide();
    CHECK(!r.planted(0, s));
    CHECK(r.planted(1, s));
  }
}

TEST_CASE("rule E with sense_fraction: the fraction of the side-by-side gap, not a fixed margin", "[rules]") {
  // two legs side by side are 9.4 mm apart at the rear limit (L cos 20 degrees); with
  // fraction 0.5 E fires below 2 r + 0.5 (9.4 - 2 r) = 5.2 mm, the fixed margin at 7 mm
  for (double gap : {0.006, 0.0045}) {
    for (double fraction : {0.0, 0.5}) {
      INFO("gap " << gap << ", fraction " << fraction);
      Rig r;
      r.legs.sense_fraction = fraction;
      r.legs.sense_distance_max = 2.0 * r.legs.radius + fraction * 2.0 * r.p.leg_length;
      const bool fires = fraction == 0.0 ? gap < r.legs.sense_distance : gap < 0.0052;
      CHECK(early_lift_at(r, gap) == fires);
    }
  }
}

TEST_CASE("the fast gears' rules: the blend follows the gear's duty, and E's distance with it", "[rules]") {
  // follow_gear: b = (0.75 - D) / (0.75 - 0.5) clamped, D = swing / (push + swing)
  Rig r;
  const auto blend_at = [&](double duty) {
    set_gear(r.legs, duty, r.st, "duty");
    follow_gear(r.legs, r.st, r.body);
    return r.legs.gear_blend;
  };
  CHECK(blend_at(0.75) == 0.0);  // the default gear: the rules as they are
  CHECK(blend_at(0.85) == 0.0);
  CHECK(blend_at(0.5) == 1.0);
  CHECK(blend_at(0.3) == 1.0);
  CHECK(blend_at(0.625) == Approx(0.5));
  CHECK(r.legs.link() == Approx(0.5 * 1.0 + 0.5 * r.legs.fast_heading_link));
  blend_at(0.75);
  CHECK(r.legs.link() == r.legs.heading_link);
  // E at the fast gear fires at 2 r + fast_sense_fraction (side-by-side gap - 2 r): with the
  // legs at -theta_max / 2 the side-by-side gap is ~9.9 mm, so 0.45 of it is ~4.7 mm; at the
  // default gear E fires within the fixed 7 mm. A pair 6 mm apart: E at the default gear only;
  // 4 mm: at both.
  for (double gap : {0.006, 0.004}) {
    for (double duty : {0.75, 0.3}) {
      INFO("gap " << gap << ", duty " << duty);
      Rig q;
      set_gear(q.legs, duty, q.st, "duty");
      follow_gear(q.legs, q.st, q.body);
      const bool fires = duty == 0.75 ? gap < q.legs.sense_distance : gap < 0.0045;
      CHECK(early_lift_at(q, gap) == fires);
    }
  }
}

TEST_CASE("a shift to a faster gear: the duty walked falls at shift_rate to the gear set", "[rules]") {
  Rig r;
  r.legs.shift_rate = 0.17;  // MillipedeParams' default
  const double sum = r.legs.gear_sum, dt = 2e-3;
  set_gear(r.legs, 0.3, r.st, "duty");
  CHECK(r.st.gear_set == 0.3);
  CHECK(walked_duty(r.st) == 0.75);  // not yet
  double expect = 0.75;
  int steps = 0;
  while (walked_duty(r.st) > 0.3 && steps < 10000) {
    shift_gear(r.legs, dt, r.st);
    expect = std::max(0.3, expect - 0.17 * dt);
    CHECK(walked_duty(r.st) == Approx(expect).margin(1e-12));
    CHECK(r.st.push_speed + r.st.swing_speed == Approx(sum));
    ++steps;
  }
  CHECK(steps == static_cast<int>(std::ceil((0.75 - 0.3) / (0.17 * dt) - 1e-9)));
  CHECK(r.st.swing_speed == sum * 0.3);  // exactly the gear set
  shift_gear(r.legs, dt, r.st);  // nothing left to shift
  CHECK(r.st.swing_speed == sum * 0.3);
  set_gear(r.legs, 0.8, r.st, "duty");  // slower: at once
  CHECK(r.st.swing_speed == sum * 0.8);
  CHECK(r.st.push_speed == sum * (1.0 - 0.8));
}

TEST_CASE("the turning gear: a head with more than turn_gear_angle left to turn walks in turn_gear", "[rules]") {
  Rig r;
  const double sum = r.legs.gear_sum, h = r.body.heading[0];
  REQUIRE(r.legs.turn_duty == 0.6);
  REQUIRE(r.legs.turn_angle == 0.2);
  const auto duty = [&] { return r.legs.swing_speed / (r.legs.push_speed + r.legs.swing_speed); };
  r.st.objective = h + 0.3;  // left to turn: 0.3 rad > 0.2
  follow_gear(r.legs, r.st, r.body);
  CHECK(r.legs.swing_speed == sum * 0.6);
  CHECK(r.legs.push_speed == sum * (1.0 - 0.6));
  CHECK(r.legs.gear_blend == Approx((0.75 - 0.6) / (0.75 - 0.5)));  // the fast gears' rules follow it
  r.st.objective = h - 0.3;  // either side
  follow_gear(r.legs, r.st, r.body);
  CHECK(duty() == Approx(0.6));
  r.st.objective = h + 0.1;  // nearly there: the creature's own gear
  follow_gear(r.legs, r.st, r.body);
  CHECK(r.legs.swing_speed == r.st.swing_speed);
  CHECK(r.legs.gear_blend == 0.0);
  r.st.objective = h + 0.3 + 2.0 * M_PI;  // the turn left is wrapped
  follow_gear(r.legs, r.st, r.body);
  CHECK(duty() == Approx(0.6));
  set_gear(r.legs, 0.3, r.st, "duty");  // a faster gear of its own is kept
  follow_gear(r.legs, r.st, r.body);
  CHECK(r.legs.swing_speed == r.st.swing_speed);
  set_gear(r.legs, 0.75, r.st, "duty");
  r.legs.turn_duty = 0.0;  // off
  follow_gear(r.legs, r.st, r.body);
  CHECK(r.legs.swing_speed == r.st.swing_speed);
  CHECK(r.st.swing_speed == sum * 0.75);  // the state's gear is never changed by it
}

TEST_CASE("the fast gears' rules: the retrograde W asks less clearance of the leg ahead", "[rules]") {
  // section 1's legs at their rear limits, planted; the leg ahead (0, s) just lifted (at its
  // rear limit, swinging: its foot beside where it was, not yet clear). At the default gear
  // W holds (1, s); in a fast gear (blend 1) the leg ahead swinging is enough
  for (double duty : {0.75, 0.3}) {
    INFO("duty " << duty);
    Rig r;
    r.legs.retrograde = true;
    set_gear(r.legs, duty, r.st, "duty");
    follow_gear(r.legs, r.st, r.body);
    const double rear = -r.legs.theta_max;
    for (int side = 0; side < 2; ++side) {
      r.set(0, side, rear, false);
      r.set(1, side, rear, true);
      r.set(2, side, rear, true);
    }
    r.decide();
    CHECK(r.planted(1, kLeft) == (duty == 0.75));
  }
}

TEST_CASE("rule_timing midstep: the touch-down and rule E judged half a step on", "[rules]") {
  // at dt = 8 ms a swing turns 0.024 rad a step; "start" reads the state at the start of the
  // step, "midstep" the swinging leg half a step on
  const double dt = 8e-3;
  for (bool midstep : {false, true}) {
    INFO("midstep " << midstep);
    // touch-down: a leg 0.4 of a step's swing short of its front limit touches down now with
    // midstep, put at the limit; "start" turns it to the limit, where it touches down next step
    // (the head's leg: no leg ahead that it could touch)
    for (double short_of : {0.4, 0.6}) {
      INFO("short of the front limit by " << short_of << " of a step's swing");
      Rig r;
      r.dt = dt;
      r.legs.midstep = midstep;
      const double th = r.legs.theta_max - short_of * r.legs.swing_speed * dt;
      r.set(0, kLeft, th, false);
      r.decide();
      CHECK(r.planted(0, kLeft) == (midstep && short_of < 0.5));
      CHECK(r.theta(0, kLeft) == r.legs.theta_max);
      // mirrored, walking backward (the tail's leg: none behind it)
      Rig b;
      b.dt = dt;
      b.legs.midstep = midstep;
      b.st.backward = 1;
      b.set(2, kLeft, -th, false);
      b.decide();
      CHECK(b.planted(2, kLeft) == (midstep && short_of < 0.5));
      CHECK(b.theta(2, kLeft) == -b.legs.theta_max);
    }
    // rule E: the posterior swinging leg (2, s) 0.3 of a step's swing before the angle at
    // which it comes within the sense distance of the planted (1, s): within it half a step
    // on (midstep lifts (1, s)), not now ("start" does not); 0.7 of a step before: neither
    for (int s = 0; s < 2; ++s) {
      for (double before : {0.3, 0.7}) {
        INFO("side " << s << ", " << before << " of a step's swing before the sense distance");
        for (bool retro : {false, true}) {
          Rig r;
          r.dt = dt;
          r.legs.midstep = midstep;
          r.legs.retrograde = retro;
          const double at = angle_for_gap(r, 1, 2, s, false, 0.0, r.legs.theta_max, r.legs.sense_distance);
          const double th = at - before * r.legs.swing_speed * dt;
          r.set(2, s, th, false);
          REQUIRE(r.gap(1, s) > r.legs.sense_distance);
          r.decide();
          const bool fires = midstep && before < 0.5;
          // direct: the anterior planted leg lifts off (E); retrograde: the posterior swinging
          // one touches down where it is
          CHECK(r.planted(1, s) == (retro || !fires));
          CHECK(r.planted(2, s) == (retro && fires));
          if (retro && fires) CHECK(r.theta(2, s) == th);
        }
      }
    }
  }
}

TEST_CASE("rule_timing midstep: a planted leg at its front limit does not lift to make way", "[rules]") {
  // Lifted within half a step's swing of its front limit, a leg touches down again at once
  // (the midstep touch-down): so under midstep rules E and Y leave it planted, and Y stops the
  // posterior leg that would touch down beside it instead; "start" is as before.
  const double dt = 8e-3;
  for (int s = 0; s < 2; ++s) {
    for (bool midstep : {false, true}) {
      // rule E: (1, s) planted short of its front limit by `short_of` of a step's swing, the
      // posterior (2, s) swinging at angle 0, within the sense distance of it (section 2 5 mm
      // behind section 1, as in a compressed body: the gap is below the hips' distance)
      for (double short_of : {0.3, 0.7}) {
        INFO("side " << s << ", midstep " << midstep << ", E, short of the limit by " << short_of);
        Rig r;
        r.dt = dt;
        r.legs.midstep = midstep;
        r.body.x[2] = r.body.x[1] - Eigen::Vector3d(0.005, 0.0, 0.0);
        const double th = r.legs.theta_max - short_of * r.legs.swing_speed * dt;
        r.set(0, s, th, true);  // (parallel to (1, s): 9.4 mm apart)
        r.set(1, s, th, true);
        r.set(2, s, 0.0, false);
        REQUIRE(r.gap(1, s) < r.legs.sense_distance);
        REQUIRE(r.gap(1, s) > 2 * r.p.leg_radius + r.legs.reach * r.legs.swing_speed * dt);  // no contact in the step
        REQUIRE(r.gap(0, s) > r.legs.sense_distance);
        r.decide();
        CHECK(r.planted(1, s) == (midstep && short_of < 0.5));
        // mirrored, walking backward: the front limit is -theta_max and the neighbour that E
        // reads is the one ahead, (0, s), 5 mm ahead of section 1
        Rig b;
        b.dt = dt;
        b.legs.midstep = midstep;
        b.st.backward = 1;
        b.body.x[0] = b.body.x[1] + Eigen::Vector3d(0.005, 0.0, 0.0);
        b.set(2, s, -th, true);  // (parallel to (1, s))
        b.set(1, s, -th, true);
        b.set(0, s, 0.0, false);
        REQUIRE(b.gap(0, s) < b.legs.sense_distance);
        REQUIRE(b.gap(0, s) > 2 * b.p.leg_radius + b.legs.reach * b.legs.swing_speed * dt);
        REQUIRE(b.gap(1, s) > b.legs.sense_distance);
        b.decide();
        CHECK(b.planted(1, s) == (midstep && short_of < 0.5));
      }
      // rule Y: (1, s) planted at its front limit, (2, s) swinging 0.3 of a step's swing short
      // of it, section 2 3 mm behind section 1 and turned (its heading found by a search) so
      // that the two legs do not touch now but would with (2, s) at the limit, where midstep
      // touches it down
      INFO("side " << s << ", midstep " << midstep << ", Y");
      Rig r;
      r.dt = dt;
      r.legs.midstep = midstep;
      r.legs.early = false;  // (the decision is Y's)
      r.body.x[2] = r.body.x[1] - Eigen::Vector3d(0.003, 0.0, 0.0);
      r.set(0, s, r.legs.theta_max, true);  // (parallel to (1, s): 9.4 mm apart)
      r.set(1, s, r.legs.theta_max, true);
      const double th = r.legs.theta_max - 0.3 * r.legs.swing_speed * dt;
      bool found = false;
      for (int i = 0; i <= 600 && !found; ++i) {
        r.body.heading[2] = -0.3 + 0.001 * i;
        r.set(2, s, r.legs.theta_max, false);
        const double at_limit = r.gap(1, s);
        r.set(2, s, th, false);
        found = at_limit < 2 * r.p.leg_radius && r.gap(1, s) > 2 * r.p.leg_radius;
      }
      REQUIRE(found);
      r.decide();
      if (midstep) {
        CHECK(r.planted(1, s));  // the anterior stays planted
        CHECK(!r.planted(2, s));  // the posterior stays up, where it was
        CHECK(r.theta(2, s) == th);
        CHECK(r.st.contact[Rig::j(1, s)] == 0);  // and the pair (1, s)-(2, s) does not touch
      } else {
        CHECK(!r.planted(1, s));  // "start": the anterior lifts off to make way
      }
    }
  }
}
