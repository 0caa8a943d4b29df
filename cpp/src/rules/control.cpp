// The control tick (perception, then the brain) and eating (rules/control.hpp).
#include "rules/control.hpp"

#include <cmath>

#include "rules/brain.hpp"
#include "world_impl.hpp"

namespace millipede {

void control_tick(World::Impl& w) {
  const double t = static_cast<double>(w.steps) * w.params.dt;
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    Millipede::Impl& c = w.body(k);
    if (!c.brain.enabled) continue;
    w.others.clear();  // capacity reserved: no allocation
    if (w.creatures.size() > 1) {
      // the other bodies an antenna can reach (the grid's candidates: a superset; the
      // nearest contact over them is the same whatever their order)
      const double reach = c.brain.antenna_length + c.brain.antenna_radius + kGridMargin;
      const Eigen::Vector3d& head = c.state.x[0];
      w.bodies.grid.query(head.array() - reach, head.array() + reach, w.neighbours);
      for (int o : w.neighbours) {
        const auto uo = static_cast<std::size_t>(o);
        if (uo != k) w.others.push_back({&w.body(uo).state.x, w.body(uo).model.radius});
      }
    }
    const double remaining = std::remainder(c.leg_state.objective - c.state.heading[0], 2.0 * M_PI);
    c.perception = sense(c.brain, c.state, t, w.obstacles, c.antenna_near, w.others.data(),
                         static_cast<int>(w.others.size()), w.food, remaining, c.brain_state.home);
    BrainTick control(w.rng, &c.leg_state.objective, &c.leg_state.backward, c.state.heading[0], &c.legs, &c.leg_state);
    think(c.brain, c.perception, c.brain_state, c.user_modes, control);
  }
}

void eat_food(World::Impl& w, double t) {
  for (std::size_t k = 0; k < w.creatures.size(); ++k) {
    Millipede::Impl& c = w.body(k);
    const Eigen::Vector2d head = c.state.x[0].head<2>();
    for (std::size_t f = 0; f < w.food.size();) {
      if ((Eigen::Vector2d(w.food[f].x, w.food[f].y) - head).norm() <= c.brain.eating_radius) {
        w.events.push_back({t, "ate", static_cast<int>(k), w.food[f].id});
        c.brain_state.home[0] = w.food[f].x;  // home: where it last ate
        c.brain_state.home[1] = w.food[f].y;
        w.food.erase(w.food.begin() + static_cast<std::ptrdiff_t>(f));
      } else {
        ++f;
      }
    }
  }
}

}  // namespace millipede
