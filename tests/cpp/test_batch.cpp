// step_all: a batch of worlds on a thread pool ends bitwise where each world ends alone,
// whatever the thread count; a failing world is reported and the others run their time.
#include <catch2/catch.hpp>

#include <atomic>
#include <memory>
#include <thread>

#include <millipede/millipede.hpp>

#include "scenes.hpp"

using namespace millipede;

namespace {

// world k: a walker from a random leg start among a few obstacles, its own seed and size
std::unique_ptr<World> make_world(int k) {
  WorldParams wp;
  wp.seed = static_cast<std::uint64_t>(k);
  wp.integrator = k % 3 == 0 ? Integrator::implicit_scalar : Integrator::implicit;
  auto w = std::make_unique<World>(wp);
  w->add_obstacle(Box{{0.15 + 0.01 * k, 0.02, 0.02}, {0.02, 0.02, 0.02}, 0.3});
  w->add_obstacle(Sphere{{0.1, -0.08, 0.01}, 0.03});
  w->add_food(0.3, 0.05 * (k % 4));
  MillipedeParams p;
  p.segments = 10 + k % 5;
  Placement pl;
  pl.random_legs = true;
  pl.brain = k % 2 == 0;
  w->add_millipede(p, pl);
  return w;
}

// a brain mode that throws after `after` seconds
class Throws : public BrainMode {
 public:
  std::string name() const override { return "throws"; }
  int priority() const override { return 30; }
  bool wants_control(const Perception& p) override { return p.time > 0.4; }
  void control(const Perception&, BrainControl&) override { throw std::runtime_error("a broken mode"); }
};

// a brain mode that holds its world's first control tick until `open` is set (and says,
// through `reached`, when a tick has come to it)
class Gate : public BrainMode {
 public:
  explicit Gate(std::atomic<bool>& open, std::atomic<bool>* reached = nullptr) : open_(open), reached_(reached) {}
  std::string name() const override { return "gate"; }
  int priority() const override { return 30; }
  bool wants_control(const Perception&) override {
    if (reached_) *reached_ = true;
    while (!open_.load()) std::this_thread::yield();
    return false;
  }
  void control(const Perception&, BrainControl&) override {}

 private:
  std::atomic<bool>& open_;
  std::atomic<bool>* reached_;
};

}  // namespace

TEST_CASE("a batch on 1 or 2 threads ends bitwise where each world ends alone", "[batch]") {
  const int n = 16;
  const double seconds = 1.0;
  std::vector<std::string> alone;
  for (int k = 0; k < n; ++k) {
    auto w = make_world(k);
    w->run(seconds);
    alone.push_back(w->get_state());
  }
  for (int threads : {1, 2, 0}) {
    DYNAMIC_SECTION("threads " << threads) {
      std::vector<std::unique_ptr<World>> owned;
      std::vector<World*> worlds;
      for (int k = 0; k < n; ++k) owned.push_back(make_world(k)), worlds.push_back(owned.back().get());
      step_all(worlds, seconds, threads);
      for (int k = 0; k < n; ++k)
        CHECK(worlds[static_cast<std::size_t>(k)]->get_state() == alone[static_cast<std::size_t>(k)]);
      CHECK(alone[0] != alone[1]);
    }
  }
}

TEST_CASE("a failing world is reported and the others run their time", "[batch]") {
  std::vector<std::unique_ptr<World>> owned;
  std::vector<World*> worlds;
  for (int k = 0; k < 4; ++k) owned.push_back(make_world(2 * k)), worlds.push_back(owned.back().get());
  worlds[2]->millipede(0).add_brain_mode(std::make_shared<Throws>());
  try {
    step_all(worlds, 1.0, 2);
    FAIL("no BatchError");
  } catch (const BatchError& e) {
    REQUIRE(e.failures().size() == 1);
    CHECK(e.failures()[0].index == 2);
    CHECK(e.failures()[0].message == "a broken mode");
    CHECK(std::string(e.what()).find("1 of 4 worlds failed; world 2: a broken mode") != std::string::npos);
  }
  for (int k : {0, 1, 3}) CHECK(worlds[static_cast<std::size_t>(k)]->time() == Approx(1.0));
  CHECK(worlds[2]->time() < 1.0);
}

TEST_CASE("a world another thread is stepping fails in the batch, untouched", "[batch]") {
  auto busy = make_world(0);
  auto free_world = make_world(2);
  std::atomic<bool> open{false};
  busy->millipede(0).add_brain_mode(std::make_shared<Gate>(open));
  std::thread other([&] { busy->run(0.5); });  // held at its first tick until `open`
  while (!busy->stepping()) std::this_thread::yield();
  std::vector<World*> worlds{free_world.get(), busy.get()};
  try {
    step_all(worlds, 0.5, 2);
    FAIL("no BatchError");
  } catch (const BatchError& e) {
    REQUIRE(e.failures().size() == 1);
    CHECK(e.failures()[0].index == 1);
    CHECK_THROWS_AS(std::rethrow_exception(e.failures()[0].error), WorldInUseError);
    CHECK(e.failures()[0].message.find("another thread") != std::string::npos);
  }
  open = true;
  other.join();
  CHECK(busy->time() == Approx(0.5));  // the other thread's run, nothing of the batch
  CHECK(free_world->time() == Approx(0.5));
}

TEST_CASE("a batch refuses bad input before stepping anything", "[batch][validation]") {
  auto a = make_world(0);
  std::vector<World*> twice{a.get(), a.get()};
  CHECK_THROWS_WITH(step_all(twice, 1.0),
                    Catch::Contains("worlds[1]") && Catch::Contains("the same World as worlds[0]"));
  std::vector<World*> one{a.get()};
  CHECK_THROWS_AS(step_all(one, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(step_all(one, 1.0, -2), std::invalid_argument);
  std::vector<World*> null{nullptr};
  CHECK_THROWS_AS(step_all(null, 1.0), std::invalid_argument);
  CHECK(a->step_count() == 0);
}

TEST_CASE("a cancelled batch stops the world it runs at a step boundary and starts no other", "[batch]") {
  std::vector<std::unique_ptr<World>> owned;
  std::vector<World*> worlds;
  for (int k = 0; k < 6; ++k) owned.push_back(make_world(2 * k)), worlds.push_back(owned.back().get());
  // world 0 (the first one the single worker takes) waits at its first tick for the first
  // poll after the worker has reached that tick, which cancels (a poll before it, while
  // the worker is still starting, does not: under load a thread can take longer than a
  // poll interval to start); the world stops at its next poll (every 1000 steps), short
  // of its 5000
  std::atomic<bool> polled{false}, reached{false};
  worlds[0]->millipede(0).add_brain_mode(std::make_shared<Gate>(polled, &reached));
  BatchOptions options;
  options.threads = 1;
  options.poll_interval = 1e-3;
  int cancels = 0;
  options.cancel = [&] {
    if (!reached.load()) return false;
    ++cancels;
    polled = true;
    return true;
  };
  BatchResult r = run_batch(worlds, 10.0, options);
  CHECK(r.cancelled);
  CHECK(cancels == 1);
  CHECK(r.failures.empty());
  CHECK(r.completed[0] == 0);
  CHECK(worlds[0]->step_count() % 1000 == 0);
  CHECK(worlds[0]->step_count() > 0);
  CHECK(worlds[0]->step_count() < 5000);
  for (std::size_t k = 1; k < worlds.size(); ++k) {
    CHECK(r.completed[k] == 0);
    CHECK(worlds[k]->step_count() == 0);
  }
}

TEST_CASE("a CommandMode steers by the command it was handed, once, at the next control tick", "[batch][brain]") {
  WorldParams wp;
  wp.seed = 3;
  World w(wp);
  Millipede& m = w.add_millipede(MillipedeParams{});
  auto agent = std::make_shared<CommandMode>("agent", 1000);
  m.add_brain_mode(agent);
  const int tick = static_cast<int>(std::lround(wp.control_period / wp.dt));
  agent->command(0.6, false);
  CHECK(agent->pending());
  w.step(tick);
  CHECK_FALSE(agent->pending());
  CHECK(m.brain_mode() == "agent");
  CHECK(m.objective_turn() > 0.0);
  CHECK(m.objective_turn() <= 0.6);
  // nothing new: it holds control and leaves the objective to run out; a batch of such
  // worlds on 2 threads ends where each ends alone
  const double left = m.objective_turn();
  w.step(tick);
  CHECK(m.objective_turn() <= left);
  std::vector<std::unique_ptr<World>> owned;
  std::vector<World*> worlds;
  std::vector<std::string> alone;
  for (int k = 0; k < 3; ++k) {
    for (int pass = 0; pass < 2; ++pass) {
      auto x = make_world(2 * k);
      auto a = std::make_shared<CommandMode>();
      x->millipede(0).add_brain_mode(a);
      a->command(0.3 * (k - 1), k == 2);
      if (pass == 0) {
        x->run(0.5);
        alone.push_back(x->get_state());
      } else {
        owned.push_back(std::move(x));
        worlds.push_back(owned.back().get());
      }
    }
  }
  step_all(worlds, 0.5, 2);
  for (std::size_t k = 0; k < worlds.size(); ++k) CHECK(worlds[k]->get_state() == alone[k]);
}
