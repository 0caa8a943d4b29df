// Why the Bullet backend applies its links as forces (MODEL.md 9): Bullet's own spring,
// btGeneric6DofSpring2Constraint, clamps its stiffness to m / (16 dt^2) (m the bodies'
// reduced mass) once omega dt > 1/4. Measured here on two 2 g bodies and a 40 N/m spring.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <btBulletDynamicsCommon.h>

namespace {

// Frequency [Hz] of two 2 g spheres joined along x by a Spring2 spring of stiffness k [N/m],
// no damping, no gravity, over 1 s of steps of dt.
double spring2_frequency(double dt, double k) {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, 0));
  btSphereShape sphere(0.004);
  btVector3 inertia;
  sphere.calculateLocalInertia(0.002, inertia);
  btRigidBody a(btRigidBody::btRigidBodyConstructionInfo(0.002, nullptr, &sphere, inertia));
  btRigidBody b(btRigidBody::btRigidBodyConstructionInfo(0.002, nullptr, &sphere, inertia));
  b.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0.0101, 0, 0)));  // 0.1 mm stretched
  a.setActivationState(DISABLE_DEACTIVATION);
  b.setActivationState(DISABLE_DEACTIVATION);
  world.addRigidBody(&a);
  world.addRigidBody(&b);
  btGeneric6DofSpring2Constraint spring(a, b, btTransform(btQuaternion::getIdentity(), btVector3(0.005, 0, 0)),
                                        btTransform(btQuaternion::getIdentity(), btVector3(-0.005, 0, 0)));
  spring.setLinearLowerLimit(btVector3(1, 0, 0));  // x free (lower > upper), y and z locked
  spring.setLinearUpperLimit(btVector3(-1, 0, 0));
  spring.setAngularLowerLimit(btVector3(0, 0, 0));
  spring.setAngularUpperLimit(btVector3(0, 0, 0));
  spring.enableSpring(0, true);
  spring.setStiffness(0, k);
  spring.setDamping(0, 0.0);
  spring.setEquilibriumPoint(0, 0.0);
  world.addConstraint(&spring, true);
  std::vector<double> s, ups;
  for (int i = 0; i < static_cast<int>(1.0 / dt); ++i) {
    world.stepSimulation(dt, 0, dt);
    s.push_back(b.getWorldTransform().getOrigin().x() - a.getWorldTransform().getOrigin().x() - 0.010);
  }
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i - 1] < 0.0 && s[i] >= 0.0) ups.push_back((static_cast<double>(i) - s[i] / (s[i] - s[i - 1])) * dt);
  }
  world.removeConstraint(&spring);
  world.removeRigidBody(&b);
  world.removeRigidBody(&a);
  REQUIRE(ups.size() >= 3);
  return static_cast<double>(ups.size() - 1) / (ups.back() - ups.front());
}

}  // namespace

TEST_CASE("Bullet's Spring2 spring keeps 40 N/m below dt = 1.25 ms and clamps it above", "[bullet]") {
  const double m = 0.001;  // reduced mass of two 2 g bodies [kg]
  const auto hz = [](double k) { return std::sqrt(k / 0.001) / (2.0 * M_PI); };
  // 1 ms: omega dt = 0.2 < 1/4, the spring as given (31.83 Hz)
  CHECK(std::abs(spring2_frequency(1e-3, 40.0) - hz(40.0)) < 0.01 * hz(40.0));
  // 2 ms (the default dt): omega dt = 0.4, clamped to m / (16 dt^2) = 15.6 N/m: 19.9 Hz
  const double clamped = m / (16.0 * 2e-3 * 2e-3);
  const double f = spring2_frequency(2e-3, 40.0);
  INFO("at dt = 2 ms: " << f << " Hz; 40 N/m would be " << hz(40.0) << ", 15.6 N/m " << hz(clamped));
  CHECK(std::abs(f - hz(clamped)) < 0.01 * hz(clamped));
}
