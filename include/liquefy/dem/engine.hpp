// The bundled 2D DEM engine (paper, "Numerical simulations"): discs of thickness l in a box
// of two lateral walls and a floor, linear spring-dashpot contacts with Coulomb sliding,
// rotation, gravity, buoyancy below a water level, leap-frog Verlet. Particle data live in
// flat arrays; neighbours come from cell lists into a Verlet list with a skin, and each
// pair's tangential spring survives list rebuilds. The step loop allocates nothing and runs
// on OpenMP threads with per-thread force buffers (deterministic for a given thread count).
// Depends only on physics (for the disc's immersed area).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "liquefy/dem/contact.hpp"

namespace liquefy::dem {

// Flat per-particle arrays. Velocities are the leap-frog half-step ones, v(t - dt/2).
struct Particles {
  std::vector<double> x, y;     // m, centre
  std::vector<double> vx, vy;   // m/s
  std::vector<double> w;        // rad/s, counter-clockwise
  std::vector<double> r;        // m
  std::vector<double> m;        // kg, rho pi r^2 l
  std::vector<double> inv_m;    // 1/kg
  std::vector<double> inv_i;    // 1/(kg m^2), 0: rotation locked
  std::vector<double> density;  // kg/m^3 (for buoyancy and reports)

  [[nodiscard]] std::size_t size() const { return x.size(); }
  // Appends a disc of radius r (m), density rho (kg/m^3), thickness l (m) at rest at (x, y).
  void add(double x0, double y0, double radius, double rho, double l);
  void resize(std::size_t n);
};

// The walls: a floor at y = 0 and two lateral walls at x = offset(t) and width + offset(t),
// offset(t) as the WallDrive below says.
struct Box {
  double width = 0.30;  // m
  bool lateral_walls = true;
  bool floor = true;
  bool floor_moves = false;  // tests: shake the floor with the walls
};

// A recorded wall motion (`liquefy dem --motion`): the acceleration a_k at tau = k dt after
// the drive starts, taken as linear between samples, with its exact integrals v_k and d_k
// (v_{k+1} = v_k + dt (a_k + a_{k+1}) / 2, d_{k+1} = d_k + dt v_k + dt^2 (a_k / 3 + a_{k+1} / 6),
// as motion/baseline.hpp integrates). Between samples the wall's displacement is the cubic
// that double-integrates the linear acceleration, so at every engine step, whatever its dt,
// the box moves exactly as the record's (interpolated) acceleration says; the record's own
// sampling never enters the engine's step. After the last sample the walls rest at d_last.
// Pure data with its evaluation: io builds one from a baseline-corrected record.
struct WallRecord {
  double dt = 0.0;              // s, > 0
  std::vector<double> a, v, d;  // m/s^2, m/s, m; the same length, at least 2
  std::uint64_t fnv1a64 = 0;    // of the samples that made it (checkpoints tell records apart by it)

  [[nodiscard]] double duration() const { return a.size() < 2 ? 0.0 : static_cast<double>(a.size() - 1) * dt; }
  // At tau s after the drive starts (tau < 0: the first sample's state).
  [[nodiscard]] double displacement(double tau) const;  // m
  [[nodiscard]] double velocity(double tau) const;      // m/s
  [[nodiscard]] double acceleration(double tau) const;  // m/s^2
  // Empty when the samples are usable, else what is wrong with them ("dt = 0", "3 a, 2 v").
  [[nodiscard]] std::string problem() const;
};

// How the walls move. A sine, offset = A sin(omega (t - t0)), is plain numbers (and the
// checkpoint's bytes); a record is shared, read-only data the engine only evaluates, so a
// sweep's runs can share one copy. This is the engine's view; the run's request is
// ShakeSpec (run.hpp) and the scene's is physics::Shaking.
struct WallDrive {
  double amplitude = 0.0;  // m (sine)
  double omega = 0.0;      // rad/s (sine)
  double t0 = 0.0;         // s, engine time at which shaking starts
  bool active = false;
  std::shared_ptr<const WallRecord> record{};  // set: the walls follow it from t0, amplitude and omega unused
};

struct EngineConfig {
  ContactLaw law;
  double dt = 1e-6;                   // s
  double thickness = 2e-4;            // m, l
  double gravity = 9.81;              // m/s^2, along -y
  std::optional<double> water_level;  // m; none: dry
  double fluid_density = 1000.0;      // kg/m^3
  Box box;
  WallDrive shaking;
  double skin = 0.0;         // m, Verlet-list skin; 0: 0.3 x mean radius
  double max_overlap = 0.1;  // 1, overlap / radius beyond which the run stops as unstable
  int threads = 1;
};

// Why a run stopped early, with where and when.
struct Instability {
  std::string what;  // "overlap 0.23 r", "non-finite position"
  long step = 0;
  double t = 0.0;
  long particle = -1;
  [[nodiscard]] std::string str() const;
};

class Engine {
 public:
  Engine(EngineConfig config, Particles particles);

  // Advances `n` steps; returns the first instability met (the state is then left as it
  // was at that step), or nothing.
  std::optional<Instability> advance(long n);

  [[nodiscard]] double time() const { return t_; }
  [[nodiscard]] long step_count() const { return step_; }
  [[nodiscard]] const Particles& particles() const { return p_; }
  Particles& mutable_particles();  // invalidates the neighbour list
  [[nodiscard]] const EngineConfig& config() const { return cfg_; }
  void set_shaking(const WallDrive& s) { cfg_.shaking = s; }
  void set_water_level(std::optional<double> level) { cfg_.water_level = level; }

  [[nodiscard]] double wall_offset() const { return wall_offset_at(t_); }      // m, lateral walls' displacement now
  [[nodiscard]] double wall_velocity() const { return wall_velocity_at(t_); }  // m/s
  [[nodiscard]] double kinetic_energy(std::size_t first = 0, std::size_t last = SIZE_MAX) const;  // J
  [[nodiscard]] double potential_energy() const;  // J, gravity + springs (no buoyancy)
  // Contacts each particle has now (for output).
  [[nodiscard]] std::vector<int> contact_counts() const;
  [[nodiscard]] long pair_count() const { return static_cast<long>(pair_i_.size()); }
  // Listed pairs in contact at the last step (the rest of the list is the skin's margin).
  [[nodiscard]] long touching_pair_count() const;
  // The tangential spring (m) of the pair (i, j) while it is in the neighbour list.
  [[nodiscard]] std::optional<double> tangential_spring(std::size_t i, std::size_t j) const;
  [[nodiscard]] long rebuilds() const { return rebuilds_; }

  // Binary state for checkpoints: restoring it continues bit for bit. A drive's record is
  // not state (it is the input): load() keeps the record this engine was configured with.
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  void rebuild_neighbours();
  // An overlap beyond max_overlap met during a force pass: which particle, how deep (in
  // radii), and with what ("grain 12", "the floor"), as seen before the positions move on.
  struct Overlap {
    long particle = -1;
    double ratio = 0.0;  // overlap, or displacement in one step, over the radius
    double limit = 0.0;  // the ratio allowed
    std::string what;    // "overlap with particle 12", "overlap with the floor", "displacement in one step"
  };
  // The pieces of one step, each over an index range, so threads split them statically.
  // `t` is the time of the step's start (the walls' position and velocity).
  void body_forces(std::size_t first, std::size_t last, double t, double* fx, double* fy, double* tq, Overlap& bad);
  void pair_forces(std::size_t first, std::size_t last, double* fx, double* fy, double* tq, Overlap& bad);
  // Leap-frog update; returns the largest squared displacement since the rebuild, and
  // records in `bad` a particle that moved more than half its radius in one step (a
  // diverging contact that bounces rather than overlaps: no contact force is resolved then).
  // `f` holds the summed forces of these particles.
  double integrate(std::size_t first, std::size_t last, const double* f, Overlap& bad);
  std::optional<Instability> end_step(double max_disp2, const Overlap& bad);
  // A particle moved more than half the skin since the last rebuild (or went non-finite).
  [[nodiscard]] bool needs_rebuild(double max_disp2) const { return !(max_disp2 <= 0.25 * skin_ * skin_); }
  [[nodiscard]] double wall_offset_at(double t) const;
  [[nodiscard]] double wall_velocity_at(double t) const;

  EngineConfig cfg_;
  Particles p_;
  double t_ = 0.0;
  long step_ = 0;
  long rebuilds_ = 0;
  // Verlet list, sorted by (i, j), with each pair's tangential spring.
  std::vector<std::uint32_t> pair_i_, pair_j_;
  std::vector<double> pair_xi_;
  std::vector<Trapezoid> pair_trap_;      // each pair's dashpot factors (contact.hpp), set at rebuilds
  std::vector<std::uint8_t> pair_touch_;  // 1 while in contact (for counts)
  // Wall contacts: tangential springs per particle for left, right and floor.
  std::vector<double> wall_xi_;           // 3 per particle
  std::vector<std::uint8_t> wall_touch_;  // bit w set while touching wall w (for counts)
  std::vector<Trapezoid> wall_trap_;      // per particle, its dashpot factors against a wall
  // The factors depend only on masses, radii and dt: recomputed (never saved) whenever the
  // particles may have changed.
  void set_trapezoids();
  std::vector<double> ref_x_, ref_y_;  // positions at the last rebuild
  double skin_ = 0.0;
  // Per-thread force buffers (fx, fy, torque), reduced after each force pass.
  std::vector<std::vector<double>> fbuf_;
  // How one step splits between threads, fixed between rebuilds (so sums happen in the same
  // order every step and runs are reproducible). Thread t owns particles [p0, p1) (body
  // forces, integration) and the pairs [k0, k1) whose first particle it owns; those pairs
  // write forces only into [lo, hi). Particle indices follow height (the bed is packed in
  // rows), so the ranges of neighbouring threads overlap by about one row: each thread zeroes
  // and each neighbour reads only that much of a buffer, instead of all 3 n values. The
  // intruder, added last, widens the range of every thread owning a grain it touches to the
  // end of the buffer: still correct, only less local.
  struct Share {
    std::size_t p0 = 0, p1 = 0, k0 = 0, k1 = 0, lo = 0, hi = 0;
  };
  std::vector<Share> shares_;
  void split_work();
  // What the pair loop reads of a particle, packed on one cache line (a pair touches two
  // particles at random; six arrays per body would cost up to twelve lines per pair). A
  // mirror of p_, refreshed at the start of advance() (mutable_particles may have edited
  // p_) and kept current by integrate(); spin_r = w r, the contact point's speed.
  struct alignas(64) Body {
    double x, y, vx, vy, spin_r, r, pad0, pad1;
  };
  std::vector<Body> body_;
  void mirror_bodies(std::size_t first, std::size_t last);
  // Scratch for rebuilds (kept to avoid allocation).
  std::vector<std::uint32_t> cell_start_, cell_items_, new_i_, new_j_, large_;
  std::vector<double> new_xi_;
  std::vector<std::uint8_t> new_touch_;
};

// Stability limit of the step (s) for contacts of reduced mass m_eff (kg): the bound of a
// grain squeezed between two such contacts, (k / m_eff) dt^2 + (nu / m_eff) dt < 2 (derived
// in engine.cpp). A single contact alone holds up to 2 sqrt(m_eff / k).
double contact_stability_limit(const ContactLaw& law, double m_eff);
// The bed's limit (s): the smallest contact_stability_limit over the normal and the
// tangential direction (where a disc's contact point moves as if it had a third of its mass)
// of the lightest grain-grain (m_min / 2) and grain-wall (m_min) contacts.
double stability_limit(const ContactLaw& law, double m_min);
// Duration scale of a contact, sqrt(m / k) (s), for the lightest grain.
double contact_time(const ContactLaw& law, double m_min);

}  // namespace liquefy::dem
