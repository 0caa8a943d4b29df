#include "mechanics/bullet/bullet_world.hpp"

#include "mechanics/native/contacts.hpp"

#include <algorithm>
#include <cmath>
#include <variant>
#include <vector>

#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <btBulletDynamicsCommon.h>

namespace millipede {

namespace {

static_assert(sizeof(btScalar) == sizeof(double), "Bullet must be built in double precision (bullet-float64)");

constexpr double kSigma[2] = {1.0, -1.0};  // left, right
constexpr double kSnap = 1e-5;             // an angle this near a limit is at it [rad]
constexpr double kNodeInertia = 1e3;       // a node's moment of inertia [kg m^2]: it does not turn

// what a collision object is (its user index); its millipede in user index 2, its node or
// leg in user index 3
enum Role : int { kGround = 1, kObstacle = 2, kNode = 3, kLeg = 4 };
// collision groups
constexpr int kGroupGround = 1 << 6, kGroupObstacle = 1 << 7, kGroupNode = 1 << 8, kGroupLeg = 1 << 9;

inline btVector3 bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d eig(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

inline btQuaternion yaw(double psi) { return btQuaternion(btVector3(0, 0, 1), psi); }

}  // namespace

// A dispatcher that knows the mechanics (for the near callback's filter and contact laws).
struct Dispatcher : btCollisionDispatcher {
  using btCollisionDispatcher::btCollisionDispatcher;
  BulletMechanics::Impl* owner = nullptr;
  btManifoldArray scratch;
};

// A btDiscreteDynamicsWorld whose step is a function of the bodies' state: no contact point
// outlives its step, and the solver sees bodies, manifolds and joints in a fixed order.
struct StepWorld : btDiscreteDynamicsWorld {
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  btAlignedObjectArray<btPersistentManifold*> sorted;
  btAlignedObjectArray<btTypedConstraint*> joints;

  void performDiscreteCollisionDetection() override {
    for (int i = 0; i < m_dispatcher1->getNumManifolds(); ++i) {
      m_dispatcher1->getManifoldByIndexInternal(i)->clearManifold();
    }
    btDiscreteDynamicsWorld::performDiscreteCollisionDetection();
  }

  void solveConstraints(btContactSolverInfo& info) override {
    sorted.resize(0);
    for (int i = 0; i < m_dispatcher1->getNumManifolds(); ++i) {
      btPersistentManifold* m = m_dispatcher1->getManifoldByIndexInternal(i);
      if (m->getNumContacts() > 0) sorted.push_back(m);
    }
    // the order of the dispatcher's manifolds depends on the history of the pairs: sort
    // by the pair's bodies (their places in the world's array, fixed at creation)
    if (sorted.size() > 1) {
      std::stable_sort(&sorted[0], &sorted[0] + sorted.size(), [](btPersistentManifold* a, btPersistentManifold* b) {
        const int a0 = a->getBody0()->getWorldArrayIndex(), a1 = a->getBody1()->getWorldArrayIndex();
        const int b0 = b->getBody0()->getWorldArrayIndex(), b1 = b->getBody1()->getWorldArrayIndex();
        const int alo = std::min(a0, a1), ahi = std::max(a0, a1), blo = std::min(b0, b1), bhi = std::max(b0, b1);
        return alo != blo ? alo < blo : ahi < bhi;
      });
    }
    joints.resize(0);
    for (int i = 0; i < m_constraints.size(); ++i) {
      if (m_constraints[i]->isEnabled()) joints.push_back(m_constraints[i]);
    }
    m_constraintSolver->prepareSolve(m_collisionObjects.size(), sorted.size());
    m_constraintSolver->solveGroup(m_collisionObjects.size() ? &m_collisionObjects[0] : nullptr,
                                   m_collisionObjects.size(), sorted.size() ? &sorted[0] : nullptr, sorted.size(),
                                   joints.size() ? &joints[0] : nullptr, joints.size(), info, m_debugDrawer,
                                   m_dispatcher1);
    m_constraintSolver->allSolved(info, m_debugDrawer);
  }
};

// One millipede's Bullet objects.
struct Creature {
  BodyModel model;
  LegModel legs;
  std::unique_ptr<btSphereShape> node_shape;
  std::unique_ptr<btCapsuleShapeX> leg_shape;
  std::vector<std::unique_ptr<btRigidBody>> nodes;  // (N)
  std::vector<std::unique_ptr<btRigidBody>> leg_bodies;  // (N x 2)
  std::vector<std::unique_ptr<btHingeConstraint>> hinges;  // (N x 2)
  btTransform leg_rest[2];     // a leg's pose at theta = 0 in its node's frame, per side
  double leg_axis_length = 0.0;  // hip to the foot's centre [m]
  double node_mass = 0.0, leg_mass = 0.0;
  std::vector<double> hinge_sign;  // +1 or -1: the hinge angle's sign against theta (N x 2)
  std::vector<std::uint8_t> pinned;  // as last given to Bullet (N)
  std::vector<Eigen::Vector3d> force;  // link and bending forces (N)
  Loads loads;                         // bending forces
  const LegState* stance = nullptr;    // the step's decisions (for the near callback)
  bool hit = false;
};

struct BulletMechanics::Impl {
  WorldParams params;
  GroundModel ground;
  btDefaultCollisionConfiguration config;
  std::unique_ptr<Dispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver;
  std::unique_ptr<StepWorld> world;
  // static objects: the ground (plane, height field) and the obstacles
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleMesh>> meshes;
  std::vector<double> field;  // the height field's heights, as Bullet reads them
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::vector<std::unique_ptr<Creature>> creatures;
  int contacts = 0;
  std::int64_t capped = 0;  // leg-steps of the last step whose motor was at its cap

  ~Impl() {
    // Bullet takes an object out of its broadphase in time proportional to all the
    // broadphase's pairs (btHashedOverlappingPairCache::removeOverlappingPairsContainingProxy),
    // and a joint out of the world in time proportional to all its joints: a large world taken
    // apart object by object is quadratic in its size (a 2000-section body: 3.5 s; 10^4:
    // minutes). The pairs are removed first, each in constant time, last first (freeing their
    // algorithms and contact manifolds); the world then destroys the objects' broadphase
    // proxies with no pair left to look through, and the joints and bodies (which the world
    // does not own) are destroyed after it.
    btOverlappingPairCache* cache = broadphase->getOverlappingPairCache();
    btBroadphasePairArray& pairs = cache->getOverlappingPairArray();
    while (pairs.size() > 0) {
      const btBroadphasePair& last = pairs[pairs.size() - 1];
      cache->removeOverlappingPair(last.m_pProxy0, last.m_pProxy1, dispatcher.get());
    }
    world.reset();
  }

  void add_static(std::unique_ptr<btCollisionShape> shape, const btTransform& pose, Role role) {
    auto o = std::make_unique<btCollisionObject>();
    o->setCollisionShape(shape.get());
    o->setWorldTransform(pose);
    o->setUserIndex(role);
    o->setUserIndex2(-1);
    o->setUserIndex3(-1);
    o->setFriction(0.0);
    o->setRestitution(0.0);
    const int group = role == kGround ? kGroupGround : kGroupObstacle;
    world->addCollisionObject(o.get(), group, kGroupNode | kGroupLeg);
    shapes.push_back(std::move(shape));
    statics.push_back(std::move(o));
  }

  // The contact law of a pair in contact: stiffness, damping, friction; false: no contact.
  bool law(const btCollisionObject* a, const btCollisionObject* b, double& k, double& c, double& mu) const {
    const int ra = a->getUserIndex(), rb = b->getUserIndex();
    if (ra == kLeg || rb == kLeg) {
      const btCollisionObject* leg = ra == kLeg ? a : b;
      const int other = ra == kLeg ? rb : ra;
      if (other == kGround) {
        const Creature& cr = *creatures[static_cast<std::size_t>(leg->getUserIndex2())];
        const auto j = static_cast<std::size_t>(leg->getUserIndex3());
        if (!cr.stance || !cr.stance->stance[j]) return false;  // the swing lift
        k = cr.legs.k_foot, c = cr.legs.c_foot, mu = cr.legs.mu;
        return true;
      }
      if (other != kObstacle) return false;
      k = ground.stiffness, c = ground.damping, mu = ground.friction;
      return true;
    }
    if (ra == kNode && rb == kNode && a->getUserIndex2() == b->getUserIndex2()) return false;  // one body
    k = ground.stiffness, c = ground.damping, mu = ground.friction;
    return true;
  }
};

namespace {

void near_callback(btBroadphasePair& pair, btCollisionDispatcher& d, const btDispatcherInfo& info) {
  auto& disp = static_cast<Dispatcher&>(d);
  const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  const auto* b = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  double k = 0.0, c = 0.0, mu = 0.0;
  if (!disp.owner->law(a, b, k, c, mu)) return;  // filtered: its manifold stays empty
  btCollisionDispatcher::defaultNearCallback(pair, d, info);
  if (!pair.m_algorithm) return;
  disp.scratch.resize(0);
  pair.m_algorithm->getAllContactManifolds(disp.scratch);
  for (int m = 0; m < disp.scratch.size(); ++m) {
    btPersistentManifold* man = disp.scratch[m];
    for (int p = 0; p < man->getNumContacts(); ++p) {
      btManifoldPoint& pt = man->getContactPoint(p);
      pt.m_contactPointFlags |= BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
      pt.m_combinedContactStiffness1 = k;
      pt.m_combinedContactDamping1 = c;
      pt.m_combinedFriction = mu;
      pt.m_combinedRestitution = 0.0;
      pt.m_combinedRollingFriction = 0.0;
      pt.m_combinedSpinningFriction = 0.0;
    }
  }
}

// The rotation of a leg about its hip's vertical by theta (+ = forward), in the node's frame.
btTransform leg_at(const Creature& c, int s, double theta) {
  const btVector3 hip(0.0, kSigma[s] * c.legs.half_width, 0.0);
  // + theta turns the leg from sideways toward forward: about -sigma z
  btTransform turn(btQuaternion(btVector3(0, 0, 1), -kSigma[s] * theta), btVector3(0, 0, 0));
  btTransform to_hip(btQuaternion::getIdentity(), hip), from_hip(btQuaternion::getIdentity(), -hip);
  return to_hip * turn * from_hip * c.leg_rest[s];
}

// Foot centre of a leg in its own frame (the capsule's +x end).
inline btVector3 foot_local(const Creature& c) { return btVector3(0.5 * c.leg_axis_length, 0, 0); }

}  // namespace

BulletMechanics::BulletMechanics(const WorldParams& params, const GroundModel& ground)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.params = params;
  m.ground = ground;
  m.dispatcher = std::make_unique<Dispatcher>(&m.config);
  m.dispatcher->owner = impl_.get();
  m.dispatcher->setNearCallback(near_callback);
  m.broadphase = std::make_unique<btDbvtBroadphase>();
  m.solver = std::make_unique<btSequentialImpulseConstraintSolver>();
  m.world = std::make_unique<StepWorld>(m.dispatcher.get(), m.broadphase.get(), m.solver.get(), &m.config);
  m.world->setGravity(btVector3(0, 0, -params.gravity));
  btContactSolverInfo& info = m.world->getSolverInfo();
  info.m_numIterations = kSolverIterations;
  info.m_splitImpulse = false;  // soft contacts act as springs only without split impulses
  info.m_solverMode = SOLVER_USE_2_FRICTION_DIRECTIONS;  // no warm starting, no random order
  m.world->getDispatchInfo().m_useContinuous = false;
  if (ground.enabled) {
    m.add_static(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), ground.height), btTransform::getIdentity(),
                 kGround);
    if (ground.has_field()) {
      m.field = ground.field;
      const auto [lo, hi] = std::minmax_element(m.field.begin(), m.field.end());
      const double zmin = std::min(*lo, 0.0), zmax = std::max(*hi, 0.0) + 1e-9;
      auto shape =
          std::make_unique<btHeightfieldTerrainShape>(ground.nx, ground.ny, m.field.data(), zmin, zmax, 2, false);
      shape->setLocalScaling(btVector3(ground.spacing, ground.spacing, 1.0));
      shape->setMargin(0.0);
      const btVector3 centre(ground.x0 + 0.5 * (ground.nx - 1) * ground.spacing,
                             ground.y0 + 0.5 * (ground.ny - 1) * ground.spacing, ground.height + 0.5 * (zmin + zmax));
      m.add_static(std::move(shape), btTransform(btQuaternion::getIdentity(), centre), kGround);
    }
  }
}

BulletMechanics::~BulletMechanics() = default;

void BulletMechanics::add_obstacle(const Shape& shape) {
  Impl& m = *impl_;
  constexpr double margin = 1e-5;
  if (const auto* b = std::get_if<Box>(&shape)) {
    auto s = std::make_unique<btBoxShape>(bt(b->half_extents));
    s->setMargin(margin);
    m.add_static(std::move(s), btTransform(yaw(b->yaw), bt(b->center)), kObstacle);
  } else if (const auto* sp = std::get_if<Sphere>(&shape)) {
    m.add_static(std::make_unique<btSphereShape>(sp->radius), btTransform(btQuaternion::getIdentity(), bt(sp->center)),
                 kObstacle);
  } else if (const auto* cy = std::get_if<Cylinder>(&shape)) {
    auto s = std::make_unique<btCylinderShapeZ>(btVector3(cy->radius, cy->radius, 0.5 * cy->height));
    s->setMargin(margin);
    m.add_static(std::move(s), btTransform(btQuaternion::getIdentity(), bt(cy->center)), kObstacle);
  } else {
    const auto& mesh = std::get<Mesh>(shape);
    auto tri = std::make_unique<btTriangleMesh>(true, false);
    for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
      auto v = [&](int c) {
        const int i = mesh.triangles(t, c);
        return btVector3(mesh.vertices(i, 0), mesh.vertices(i, 1), mesh.vertices(i, 2));
      };
      tri->addTriangle(v(0), v(1), v(2), false);
    }
    auto s = std::make_unique<btBvhTriangleMeshShape>(tri.get(), true);
    s->setMargin(0.0);
    m.meshes.push_back(std::move(tri));
    m.add_static(std::move(s), btTransform::getIdentity(), kObstacle);
  }
}

int BulletMechanics::add_body(const BodyModel& model, const LegModel& legs, const BodyState& state) {
  Impl& m = *impl_;
  // the broadphase finds the new bodies' pairs at the next step, not as each is added: added
  // one by one, each would be tested against the tree at once (quadratic in a long body's
  // size: a 10^4-section body took 12 s to add)
  struct Deferred {
    btDbvtBroadphase& b;
    bool was;
    ~Deferred() { b.m_deferedcollide = was; }
  } deferred{*m.broadphase, m.broadphase->m_deferedcollide};
  m.broadphase->m_deferedcollide = true;
  auto c = std::make_unique<Creature>();
  const int id = static_cast<int>(m.creatures.size());
  c->model = model;
  c->legs = legs;
  const int n = model.n;
  const double mass = model.mass.empty() ? 0.0 : model.mass[0];
  c->leg_mass = legs.enabled ? kLegMassFraction * mass : 0.0;
  c->node_mass = mass - 2.0 * c->leg_mass;
  c->node_shape = std::make_unique<btSphereShape>(model.radius);
  c->force.assign(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  c->loads.resize(n);
  c->pinned = model.pinned;
  const double friction = 0.0;  // the near callback gives every contact its law
  // a node does not rotate: an angular factor 0, and an inertia so large that the
  // solver's joint rows (whose effective masses use the inertia, not the angular factor)
  // see a node that does not turn either: a leg's motor then turns the leg, not its node
  const btVector3 inertia(kNodeInertia, kNodeInertia, kNodeInertia);
  for (int i = 0; i < n; ++i) {
    const bool pinned = c->pinned[static_cast<std::size_t>(i)] != 0;
    btRigidBody::btRigidBodyConstructionInfo ci(pinned ? 0.0 : c->node_mass, nullptr, c->node_shape.get(),
                                                pinned ? btVector3(0, 0, 0) : inertia);
    ci.m_friction = friction;
    auto b = std::make_unique<btRigidBody>(ci);
    b->setAngularFactor(0.0);  // the section's orientation is kinematic
    b->setActivationState(DISABLE_DEACTIVATION);
    b->setUserIndex(kNode);
    b->setUserIndex2(id);
    b->setUserIndex3(i);
    // where the body is, before the broadphase sees it: bodies all added at the origin would
    // all overlap, N^2 / 2 pairs for the broadphase to make and then drop (quadratic in N)
    b->setWorldTransform(
        btTransform(yaw(state.heading[static_cast<std::size_t>(i)]), bt(state.x[static_cast<std::size_t>(i)])));
    m.world->addRigidBody(b.get(), kGroupNode, kGroupGround | kGroupObstacle | kGroupNode);
    c->nodes.push_back(std::move(b));
  }
  if (legs.enabled) {
    // the foot's centre sits leg_radius above the native foot, so that the capsule's end
    // touches the ground where the native foot does: reach out, drop - r down
    const double r = legs.radius;
    const double out = legs.reach, down = legs.drop - r;
    c->leg_axis_length = std::sqrt(out * out + down * down);
    c->leg_shape = std::make_unique<btCapsuleShapeX>(r, c->leg_axis_length);
    // a rod's inertia across it, about every axis: a capsule's own inertia about its long
    // axis is ~2000 times smaller, and the hinge's rows then spin the leg about that axis
    // instead of turning it (measured: a motor at 3 rad/s turned a leg at 0.05 rad/s)
    btVector3 leg_inertia;
    c->leg_shape->calculateLocalInertia(c->leg_mass, leg_inertia);
    const double across = std::max(leg_inertia.y(), leg_inertia.z());
    leg_inertia = btVector3(across, across, across);
    for (int s = 0; s < 2; ++s) {
      const btVector3 hip(0.0, kSigma[s] * legs.half_width, 0.0);
      const btVector3 axis = btVector3(0.0, kSigma[s] * out, -down).normalized();  // hip -> foot at theta = 0
      const btVector3 side = btVector3(0, 0, 1).cross(axis).normalized();
      const btVector3 third = axis.cross(side);
      btMatrix3x3 basis(axis.x(), side.x(), third.x(), axis.y(), side.y(), third.y(), axis.z(), side.z(), third.z());
      c->leg_rest[s] = btTransform(basis, hip + 0.5 * c->leg_axis_length * axis);
    }
    c->hinge_sign.assign(static_cast<std::size_t>(2 * n), 1.0);
    for (int i = 0; i < n; ++i) {
      for (int s = 0; s < 2; ++s) {
        btRigidBody::btRigidBodyConstructionInfo ci(c->leg_mass, nullptr, c->leg_shape.get(), leg_inertia);
        ci.m_friction = friction;
        auto b = std::make_unique<btRigidBody>(ci);
        b->setActivationState(DISABLE_DEACTIVATION);
        b->setUserIndex(kLeg);
        b->setUserIndex2(id);
        b->setUserIndex3(2 * i + s);
        b->setWorldTransform(c->nodes[static_cast<std::size_t>(i)]->getWorldTransform() * c->leg_rest[s]);
        m.world->addRigidBody(b.get(), kGroupLeg, kGroupGround | kGroupObstacle);
        // the hinge: in the node's frame at the hip, its z axis the vertical, its x axis the
        // leg's sideways direction at theta = 0; the same frame in the leg's
        const btVector3 hip(0.0, kSigma[s] * legs.half_width, 0.0);
        const btVector3 z(0, 0, -kSigma[s]), x(0, kSigma[s], 0);
        const btVector3 y = z.cross(x);
        btTransform frame_a(btMatrix3x3(x.x(), y.x(), z.x(), x.y(), y.y(), z.y(), x.z(), y.z(), z.z()), hip);
        btTransform frame_b = c->leg_rest[s].inverse() * frame_a;
        auto h =
            std::make_unique<btHingeConstraint>(*c->nodes[static_cast<std::size_t>(i)], *b, frame_a, frame_b, false);
        // which way the hinge counts: its angle at theta = +0.1
        const btTransform probe = leg_at(*c, s, 0.1);
        const double a = h->getHingeAngle(btTransform::getIdentity(), probe);
        c->hinge_sign[static_cast<std::size_t>(2 * i + s)] = a >= 0.0 ? 1.0 : -1.0;
        // the limits exact: the motor's approach to a limit and the stop's correction each
        // close the whole gap in a step (stop ERP 1, bias 1; Bullet's default ERP 0.2 closed 20%
        // of it a step, ~36 steps to a touch-down, a delay proportional to dt), and the stop
        // takes a leg's rate without a bounce (relaxation 0)
        h->setLimit(-legs.theta_max, legs.theta_max, 0.9, 1.0, 0.0);
        h->setParam(BT_CONSTRAINT_STOP_ERP, 1.0);
        h->setParam(BT_CONSTRAINT_STOP_CFM, 0.0);  // the stop rigid
        m.world->addConstraint(h.get(), true);  // a leg does not collide with its node
        c->leg_bodies.push_back(std::move(b));
        c->hinges.push_back(std::move(h));
      }
    }
  }
  m.creatures.push_back(std::move(c));
  return id;
}

int BulletMechanics::contact_count() const { return impl_->contacts; }

std::int64_t BulletMechanics::motor_capped() const { return impl_->capped; }

namespace {

// Leg s of section i at t (its node at `pose`, moving at v): its pose, its hinge rate, and its
// motor set for the step.
void put_leg(Creature& c, const BulletBodyStep& in, int i, int s, const btTransform& pose, const btVector3& v,
             double dt) {
  const auto j = static_cast<std::size_t>(2 * i + s);
  btRigidBody& leg = *c.leg_bodies[j];
  btHingeConstraint& hinge = *c.hinges[j];
  const double theta = (*in.theta_at_t)[j];
  const btTransform lp = pose * leg_at(c, s, theta);
  leg.setWorldTransform(lp);
  leg.setInterpolationWorldTransform(lp);
  leg.updateInertiaTensor();
  leg.clearForces();
  // the motor's speed: in stance, push (held at the rear limit); in swing, reach the angle the
  // rules chose
  const bool planted = in.legs_state->stance[j] != 0;
  const double dir = in.legs_state->backward ? -1.0 : 1.0;
  const double target =
      planted ? dir * std::max(dir * theta - in.legs->push_speed * dt, -c.legs.theta_max) : in.legs_state->theta[j];
  const double omega = (target - theta) / dt;
  // the leg's hinge rate at t, from the state (the legs are massless in it): a swinging leg
  // turns at the rate the rules command, a planted one at the rate that keeps its foot still
  // over the moving node (turning by theta moves the foot by -sigma z x rho, rho the hip-to-foot
  // offset), within the limits. Not from rest: the momentum of a leg of kLegMassFraction does
  // not shrink with dt where the motor's and the friction's impulses do (from rest, 0.25 ms
  // walked incoherently)
  //
  // the motor: a swinging leg is servoed to the rules' angle (up to the torque limit); a planted
  // one drives with the native law's finite gain, a torque motor_gain r^2 (omega - rate) at the
  // hinge (the native hip force motor_gain (push_speed r - v_t) times r), evaluated at t and
  // capped at the torque limit: the hinge motor reaches omega within the step only if that
  // torque suffices. (A motor rigid up to the limit held a planted foot at friction's cap
  // in 52-86% of stance steps, a slip that grew as dt shrank.)
  const btVector3 hip = pose * btVector3(0.0, kSigma[s] * c.legs.half_width, 0.0);
  double rate = omega, cap = in.legs->torque_limit;
  if (planted) {
    btVector3 rho = lp * foot_local(c) - hip;
    rho.setZ(0.0);
    const btVector3 u = btVector3(0, 0, 1).cross(rho);
    const double r2 = u.length2();  // |rho|^2, r^2 of the motor law
    rate = r2 > 0.0 ? kSigma[s] * btVector3(v.x(), v.y(), 0.0).dot(u) / r2 : 0.0;
    rate = std::clamp(rate, (-c.legs.theta_max - theta) / dt, (c.legs.theta_max - theta) / dt);
    cap = std::min(cap, in.legs->motor_gain * r2 * std::abs(omega - rate));
  }
  hinge.enableAngularMotor(true, c.hinge_sign[j] * omega, cap * dt);
  const btVector3 spin(0.0, 0.0, -kSigma[s] * rate);
  leg.setAngularVelocity(spin);
  leg.setLinearVelocity(v + spin.cross(lp.getOrigin() - hip));
}

// The state at t of one millipede into its Bullet bodies (poses, velocities, the forces of its
// links and bending), and its legs' motors set for the step.
void put_body(BulletMechanics::Impl& m, Creature& c, BulletBodyStep& in, double dt) {
  const BodyState& st = *in.state;
  c.stance = in.legs_state;
  c.hit = false;
  const int n = c.model.n;
  // the forces at t: links (the native functions), bending
  std::fill(c.force.begin(), c.force.end(), Eigen::Vector3d::Zero());
  add_link_forces(*in.model, st, c.force.data());
  start_loads(*in.model, 0.0, c.loads);
  add_bending_forces(*in.model, st, c.loads);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    btRigidBody& node = *c.nodes[ui];
    const bool pinned = in.model->pinned[ui] != 0;
    if (pinned != (c.pinned[ui] != 0)) {
      node.setMassProps(pinned ? 0.0 : c.node_mass,
                        pinned ? btVector3(0, 0, 0) : btVector3(kNodeInertia, kNodeInertia, kNodeInertia));
      node.setGravity(btVector3(0, 0, -m.params.gravity));
      c.pinned[ui] = pinned ? 1 : 0;
    }
    const btTransform pose(yaw(st.heading[ui]), bt(st.x[ui]));
    node.setWorldTransform(pose);
    node.setInterpolationWorldTransform(pose);
    node.updateInertiaTensor();  // of this pose, not of the last step's (hidden state)
    node.setLinearVelocity(pinned ? btVector3(0, 0, 0) : bt(st.v[ui]));
    node.setAngularVelocity(btVector3(0, 0, 0));
    node.clearForces();
    if (!pinned) node.applyCentralForce(bt(c.force[ui] + c.loads.f[ui]));
    if (!c.legs.enabled) continue;
    for (int s = 0; s < 2; ++s) put_leg(c, in, i, s, pose, node.getLinearVelocity(), dt);
  }
}

// Which millipedes touched an obstacle in the step (a contact point at or below zero distance).
void find_hits(BulletMechanics::Impl& m) {
  m.contacts = 0;
  for (int i = 0; i < m.world->sorted.size(); ++i) {
    const btPersistentManifold* man = m.world->sorted[i];
    m.contacts += man->getNumContacts();
    const int r0 = man->getBody0()->getUserIndex(), r1 = man->getBody1()->getUserIndex();
    if (r0 != kObstacle && r1 != kObstacle) continue;
    const btCollisionObject* body = r0 == kObstacle ? man->getBody1() : man->getBody0();
    for (int p = 0; p < man->getNumContacts(); ++p) {
      if (man->getContactPoint(p).getDistance() <= 0.0) {
        m.creatures[static_cast<std::size_t>(body->getUserIndex2())]->hit = true;
        break;
      }
    }
  }
}

// The state at t + dt of one millipede out of its Bullet bodies: node positions and
// velocities, the legs' angles, planted feet and slipping.
void take_body(Creature& c, BulletBodyStep& out) {
  BodyState& st = *out.state;
  out.hit = c.hit;
  c.stance = nullptr;
  const int n = c.model.n;
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const btRigidBody& node = *c.nodes[ui];
    if (!c.pinned[ui]) {
      st.x[ui] = eig(node.getWorldTransform().getOrigin());
      st.v[ui] = eig(node.getLinearVelocity());
    }
    if (!c.legs.enabled) continue;
    LegState& ls = *out.legs_state;
    const double dir = ls.backward ? -1.0 : 1.0;
    const double psi = st.heading[ui];
    const Eigen::Vector3d fwd(std::cos(psi), std::sin(psi), 0.0), lft(-std::sin(psi), std::cos(psi), 0.0);
    for (int s = 0; s < 2; ++s) {
      const auto j = static_cast<std::size_t>(2 * i + s);
      const btRigidBody& leg = *c.leg_bodies[j];
      const btTransform& lp = leg.getWorldTransform();
      const Eigen::Vector3d axis = eig(lp.getBasis().getColumn(0));  // hip -> foot
      // the physical angle, not clamped (the next step starts the leg from it: a clamped
      // angle would carry a planted foot forward); the hinge's limits hold it near
      // +-theta_max. The rules test the limits exactly: an angle short of one by less than
      // kSnap is taken at it
      double theta = std::atan2(axis.dot(fwd), kSigma[s] * axis.dot(lft));
      const double rear = -dir * theta - c.legs.theta_max;  // > 0: short of the rear limit
      if (ls.stance[j] && rear > -kSnap && rear < kSnap && rear > 0.0) theta = -dir * c.legs.theta_max;
      const double front = c.legs.theta_max - dir * theta;  // > 0: short of the front limit
      if (!ls.stance[j] && front > 0.0 && front < kSnap) theta = dir * c.legs.theta_max;
      ls.theta[j] = theta;
      if (ls.stance[j]) {
        const btVector3 foot = lp * foot_local(c);
        ls.anchor[j] = eig(foot) - Eigen::Vector3d(0.0, 0.0, c.legs.radius);
        const btVector3 vf = leg.getVelocityInLocalPoint(foot - lp.getOrigin());
        const double slide = std::hypot(vf.x(), vf.y());
        ls.slipping[j] = slide > 0.05 * out.legs->push_speed * c.legs.reach ? 1 : 0;
      } else {
        ls.slipping[j] = 0;
      }
    }
  }
}

// The legs of one millipede whose motor was at its impulse cap in the step: the hinge's last
// row (the motor's, or the stop's at a limit, then uncapped) carried the cap.
int count_capped(const Creature& c, double cap) {
  int n = 0;
  for (const auto& h : c.hinges) {
    const double impulse = std::abs(h->getAppliedImpulse());
    if (impulse > (1.0 - 1e-9) * cap && impulse < (1.0 + 1e-9) * cap) ++n;
  }
  return n;
}

}  // namespace

void BulletMechanics::step(double dt, BulletBodyStep* bodies, int count) {
  Impl& m = *impl_;
  // 1. the state at t into the Bullet bodies; the forces of the links and of bending
  for (int b = 0; b < count; ++b) put_body(m, *m.creatures[static_cast<std::size_t>(b)], bodies[b], dt);
  // 2. one Bullet step
  m.world->stepSimulation(dt, 0, dt);
  // 3. the state at t + dt out of the Bullet bodies
  find_hits(m);
  m.capped = 0;
  for (int b = 0; b < count; ++b) {
    Creature& c = *m.creatures[static_cast<std::size_t>(b)];
    take_body(c, bodies[b]);
    m.capped += count_capped(c, bodies[b].legs->torque_limit * dt);
  }
}

}  // namespace millipede
