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
  implicit = 0,         ///< linearised backward Euler, full spring Jacobian, block-tridiagonal O(N) solve
  implicit_scalar = 1,  ///< the paper's scheme (eqs. 8-13): one scalar tridiagonal matrix, O(N) Thomas solve
  explicit_euler = 2,   ///< the paper's eqs. 6-7 (symplectic Euler); Python name "explicit"
};

/// Rigid-body backend for the legs.
enum class Backend : std::int32_t {
  native = 0,  ///< the library's own dynamics
  bullet = 1,  ///< Bullet Physics (not built yet: asking for it raises)
};

/// Name used in Python and in messages: "implicit", "implicit_scalar", "explicit".
const char* to_string(Integrator integrator);
/// "native" or "bullet".
const char* to_string(Backend backend);
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Integrator parse_integrator(const std::string& name, const char* field = "WorldParams.integrator");
/// Parses a name; throws std::invalid_argument naming `field` and the value if unknown.
Backend parse_backend(const std::string& name, const char* field = "WorldParams.backend");

/// Parameters of one millipede's body. Units SI. Index 0 is the head.
struct MillipedeParams {
  /// Number of sections (mass nodes) N, >= 2. Default 20.
  int segments = 20;
  /// Rest length L of every link between neighbouring nodes [m], > 0. Default 0.01.
  double segment_length = 0.01;
  /// Mass m_i of every node [kg], > 0. Default 0.002.
  double segment_mass = 0.002;
  /// Spring stiffness k_s of every link [N/m], >= 0. Default 40.
  double spring_stiffness = 40.0;
  /// Damping k_d of every link, along the link [N s/m], >= 0. Default 0.1.
  double spring_damping = 0.1;
  /// Body width [m], > 0: each node touches the ground as a sphere of radius
  /// body_width / 2. Default 0.008.
  double body_width = 0.008;

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;

  /// Calls f(name, member pointer, docstring) for every field, in declaration order.
  template <class F>
  static void fields(F&& f) {
    f("segments", &MillipedeParams::segments, "Number of sections (mass nodes) N, >= 2. Default 20.");
    f("segment_length", &MillipedeParams::segment_length,
      "Rest length L of every link between neighbouring nodes [m], > 0. Default 0.01.");
    f("segment_mass", &MillipedeParams::segment_mass, "Mass m_i of every node [kg], > 0. Default 0.002.");
    f("spring_stiffness", &MillipedeParams::spring_stiffness,
      "Spring stiffness k_s of every link [N/m], >= 0. Default 40.");
    f("spring_damping", &MillipedeParams::spring_damping,
      "Damping k_d of every link, along the link [N s/m], >= 0. Default 0.1.");
    f("body_width", &MillipedeParams::body_width,
      "Body width [m], > 0; each node touches the ground as a sphere of radius body_width/2. "
      "Default 0.008.");
  }
};

/// Parameters of a world: time step, integrator, gravity, ground. Units SI, z is up.
struct WorldParams {
  /// Physics time step [s], > 0. Default 1e-3.
  double dt = 1e-3;
  /// Body integrator. Default Integrator::implicit.
  Integrator integrator = Integrator::implicit;
  /// Rigid-leg backend. Default Backend::native.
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

  /// Throws std::invalid_argument naming the first bad field and its value.
  void validate() const;

  /// Calls f(name, member pointer, docstring) for every field, in declaration order.
  template <class F>
  static void fields(F&& f) {
    f("dt", &WorldParams::dt, "Physics time step [s], > 0. Default 1e-3.");
    f("integrator", &WorldParams::integrator,
      "Body integrator: 'implicit' (backward Euler, full spring Jacobian, O(N) block solve), "
      "'implicit_scalar' (the paper's scheme, O(N) Thomas solve) or 'explicit' (symplectic "
      "Euler, the paper's eqs. 6-7). Default 'implicit'.");
    f("backend", &WorldParams::backend,
      "Rigid-leg backend: 'native' or 'bullet' (not available yet). Default 'native'.");
    f("gravity", &WorldParams::gravity, "Gravitational acceleration along -z [m/s^2], >= 0. Default 9.81.");
    f("seed", &WorldParams::seed, "Seed of the world's random stream. Default 0.");
    f("ground", &WorldParams::ground, "Whether the ground plane z = ground_height exists. Default True.");
    f("ground_height", &WorldParams::ground_height, "Height of the ground plane [m]. Default 0.");
    f("ground_stiffness", &WorldParams::ground_stiffness,
      "Penalty stiffness of a node's ground contact [N/m], > 0. Default 2000.");
    f("ground_damping", &WorldParams::ground_damping,
      "Damping of a node's ground contact along the normal [N s/m], >= 0. Default 1.0.");
    f("ground_friction", &WorldParams::ground_friction,
      "Coulomb friction coefficient mu between nodes and ground, >= 0. Default 0.8.");
    f("friction_slip_speed", &WorldParams::friction_slip_speed,
      "Slip speed below which Coulomb friction is regularised to viscous [m/s], > 0; a force below mu N makes a node creep at v_slip F / (mu N). Default 1e-5.");
    f("max_speed", &WorldParams::max_speed,
      "A node faster than this is taken as a diverging run [m/s], > 0. Default 1000.");
  }
};

}  // namespace millipede
