#include "liquefy/dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <thread>

#include "liquefy/core/error.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/physics/shape.hpp"

// The step's three loops are compiled twice, for baseline x86-64 and for x86-64-v3 (AVX2,
// whose three-operand forms spare the register copies and stack spills of SSE2 code: 3 %
// fewer cycles a particle-step, README "The DEM step"), and the loader picks the one the CPU
// runs. -ffp-contract=off (CMakeLists.txt) keeps FMA out of the v3 clone, so both give the
// same bits and a run is the same on any x86-64 machine. Not under clang (the fuzz build) or
// the sanitizers, whose instrumentation of the loader's resolver gains nothing.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__) && \
    !defined(__SANITIZE_ADDRESS__)
#define LIQUEFY_DEM_CLONES [[gnu::target_clones("arch=x86-64-v3", "default")]]
#else
#define LIQUEFY_DEM_CLONES
#endif

namespace liquefy::dem {

void Particles::add(double x0, double y0, double radius, double rho, double l) {
  const double mass = rho * pi * radius * radius * l;
  x.push_back(x0);
  y.push_back(y0);
  vx.push_back(0.0);
  vy.push_back(0.0);
  w.push_back(0.0);
  r.push_back(radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_i.push_back(2.0 / (mass * radius * radius));  // I = m r^2 / 2 for a disc
  density.push_back(rho);
}

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &vx, &vy, &w, &r, &m, &inv_m, &inv_i, &density}) v->resize(n);
}

std::string Instability::str() const {
  return what + " at step " + std::to_string(step) + ", t = " + fmt(t) + " s" +
         (particle >= 0 ? ", particle " + std::to_string(particle) : "");
}

double contact_stability_limit(const ContactLaw& law, double m_eff) {
  // One contact alone, with its dashpot trapezoidal, is stable up to the spring's limit
  // 2 sqrt(m_eff / k) whatever nu. A bed is not: a grain squeezed between two contacts whose
  // far bodies move against it (the top mode of a force chain, or a grain between two walls)
  // sees both forces, each damped with its own contact's factor. For a displacement
  // x_n ~ z^n that mode obeys, with w = k dt^2 / m_eff and g = nu dt / (2 m_eff),
  //   (1 + g) z^2 - 2 (1 - w - g) z + (1 - 3 g) = 0,
  // whose roots stay inside the unit circle (Jury's test) while w + 2 g < 2, i.e.
  //   (k / m_eff) dt^2 + (nu / m_eff) dt < 2.
  // (The old dashpot on v_{n-1/2} gives w + 4 g < 2 there, and w + 4 g < 4 for one contact.)
  const double a = law.k / m_eff, b = law.nu / m_eff;
  return (-b + std::sqrt(b * b + 8.0 * a)) / (2.0 * a);
}

double stability_limit(const ContactLaw& law, double m_min) {
  // Lightest reduced masses: normal grain-grain m/2, grain-wall m; tangential a third of
  // those (the contact point of a disc, I = m r^2 / 2, responds as if of mass m/3).
  double limit = INFINITY;
  for (double m_eff : {m_min / 2.0, m_min, m_min / 6.0, m_min / 3.0})
    limit = std::min(limit, contact_stability_limit(law, m_eff));
  return limit;
}

double contact_time(const ContactLaw& law, double m_min) { return std::sqrt(m_min / law.k); }

Engine::Engine(EngineConfig config, Particles particles) : cfg_(std::move(config)), p_(std::move(particles)) {
  const std::size_t n = p_.size();
  if (n == 0) throw ConfigError("", "dem", "needs at least one particle");
  if (cfg_.threads < 1) cfg_.threads = 1;
  double r_mean = 0.0;
  for (double r : p_.r) r_mean += r;
  r_mean /= static_cast<double>(n);
  skin_ = cfg_.skin > 0.0 ? cfg_.skin : 0.3 * r_mean;
  wall_xi_.assign(3 * n, 0.0);
  wall_touch_.assign(n, 0);
  fbuf_.assign(static_cast<std::size_t>(cfg_.threads), std::vector<double>(3 * n, 0.0));
  rebuild_neighbours();
}

Particles& Engine::mutable_particles() {
  ref_x_.clear();  // forces a rebuild before the next step
  return p_;
}

namespace {
// The sample interval holding tau and the time into it: k in [0, n-2], u in [0, dt]; past
// the last sample, k = n-2 and u = dt with `after` set (the walls then rest).
struct Interval {
  std::size_t k = 0;
  double u = 0.0;
  bool after = false;
};
Interval interval_of(const WallRecord& r, double tau) {
  const std::size_t last = r.a.size() - 2;
  if (!(tau > 0.0)) return {0, 0.0, false};
  const double x = tau / r.dt;
  if (x > static_cast<double>(last + 1)) return {last, r.dt, true};
  const auto k = std::min(last, static_cast<std::size_t>(x));  // the last sample itself: the end of the last interval
  return {k, tau - static_cast<double>(k) * r.dt, false};
}
}  // namespace

double WallRecord::displacement(double tau) const {
  const auto [k, u, after] = interval_of(*this, tau);
  if (after) return d.back();
  const double slope = (a[k + 1] - a[k]) / dt;
  return d[k] + u * (v[k] + u * (0.5 * a[k] + u * slope / 6.0));
}

double WallRecord::velocity(double tau) const {
  const auto [k, u, after] = interval_of(*this, tau);
  if (after) return 0.0;
  const double slope = (a[k + 1] - a[k]) / dt;
  return v[k] + u * (a[k] + 0.5 * u * slope);
}

double WallRecord::acceleration(double tau) const {
  const auto [k, u, after] = interval_of(*this, tau);
  if (after) return 0.0;
  return a[k] + u * (a[k + 1] - a[k]) / dt;
}

std::string WallRecord::problem() const {
  if (!(dt > 0.0 && std::isfinite(dt))) return "dt = " + std::to_string(dt) + " (> 0 and finite needed)";
  if (a.size() < 2) return std::to_string(a.size()) + " sample(s) (at least 2 needed)";
  if (v.size() != a.size() || d.size() != a.size())
    return std::to_string(a.size()) + " a, " + std::to_string(v.size()) + " v, " + std::to_string(d.size()) + " d";
  for (const auto* x : {&a, &v, &d})
    for (double y : *x)
      if (!std::isfinite(y)) return "a non-finite sample";
  return {};
}

double Engine::wall_offset_at(double t) const {
  const auto& s = cfg_.shaking;
  if (!s.active) return 0.0;
  if (s.record) return s.record->displacement(t - s.t0);
  return s.amplitude * std::sin(s.omega * (t - s.t0));
}

double Engine::wall_velocity_at(double t) const {
  const auto& s = cfg_.shaking;
  if (!s.active) return 0.0;
  if (s.record) return s.record->velocity(t - s.t0);
  return s.amplitude * s.omega * std::cos(s.omega * (t - s.t0));
}

void Engine::rebuild_neighbours() {
  const std::size_t n = p_.size();
  ++rebuilds_;
  // Large particles (the intruder) are paired by brute force; the rest through cells of
  // side 2 r_max + skin, so each grain needs only its own and the 8 surrounding cells.
  double r_sum = 0.0;
  for (double r : p_.r) r_sum += r;
  const double large = 2.0 * r_sum / static_cast<double>(n);
  double r_max = 0.0, x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    if (p_.r[i] <= large) r_max = std::max(r_max, p_.r[i]);
    x_lo = std::min(x_lo, p_.x[i]);
    x_hi = std::max(x_hi, p_.x[i]);
    y_lo = std::min(y_lo, p_.y[i]);
    y_hi = std::max(y_hi, p_.y[i]);
  }
  const double cell = 2.0 * r_max + skin_;
  // Bounded grid: a particle flung far away shares an edge cell rather than growing it.
  const auto ncx = static_cast<std::size_t>(std::clamp(std::floor((x_hi - x_lo) / cell) + 1.0, 1.0, 4096.0));
  const auto ncy = static_cast<std::size_t>(std::clamp(std::floor((y_hi - y_lo) / cell) + 1.0, 1.0, 4096.0));
  auto cell_of = [&](std::size_t i) {
    const auto cx = std::min(ncx - 1, static_cast<std::size_t>(std::max(0.0, (p_.x[i] - x_lo) / cell)));
    const auto cy = std::min(ncy - 1, static_cast<std::size_t>(std::max(0.0, (p_.y[i] - y_lo) / cell)));
    return cy * ncx + cx;
  };
  // Counting sort of the small particles into cells.
  cell_start_.assign(ncx * ncy + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (p_.r[i] <= large) ++cell_start_[cell_of(i) + 1];
  for (std::size_t c = 0; c < ncx * ncy; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_items_.resize(cell_start_.back());
  {
    std::vector<std::uint32_t>& fill = new_i_;  // reused as a cursor array
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      if (p_.r[i] <= large) cell_items_[fill[cell_of(i)]++] = static_cast<std::uint32_t>(i);
  }

  new_i_.clear();
  new_j_.clear();
  large_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (p_.r[i] > large) large_.push_back(static_cast<std::uint32_t>(i));
  auto near = [&](std::size_t i, std::size_t j) {
    const double dx = p_.x[j] - p_.x[i], dy = p_.y[j] - p_.y[i];
    const double reach = p_.r[i] + p_.r[j] + skin_;
    return dx * dx + dy * dy < reach * reach;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t first = new_j_.size();
    if (p_.r[i] <= large) {
      const std::size_t c = cell_of(i), cx = c % ncx, cy = c / ncx;
      for (std::size_t yy = cy > 0 ? cy - 1 : 0; yy <= std::min(ncy - 1, cy + 1); ++yy)
        for (std::size_t xx = cx > 0 ? cx - 1 : 0; xx <= std::min(ncx - 1, cx + 1); ++xx) {
          const std::size_t cc = yy * ncx + xx;
          for (std::uint32_t k = cell_start_[cc]; k < cell_start_[cc + 1]; ++k) {
            const std::uint32_t j = cell_items_[k];
            if (j > i && near(i, j)) new_j_.push_back(j);
          }
        }
    }
    if (p_.r[i] > large) {
      for (std::size_t j = i + 1; j < n; ++j)
        if (near(i, j)) new_j_.push_back(static_cast<std::uint32_t>(j));
    } else {
      for (const std::uint32_t j : large_)  // pairs of a small particle with a large one
        if (j > i && near(i, j)) new_j_.push_back(j);
    }
    std::sort(new_j_.begin() + static_cast<std::ptrdiff_t>(first), new_j_.end());
    new_i_.resize(new_j_.size(), static_cast<std::uint32_t>(i));
  }

  // Carry each surviving pair's tangential spring over: both lists are sorted by (i, j).
  new_xi_.assign(new_j_.size(), 0.0);
  new_touch_.assign(new_j_.size(), 0);
  std::size_t o = 0;
  for (std::size_t k = 0; k < new_j_.size(); ++k) {
    while (o < pair_i_.size() && (pair_i_[o] < new_i_[k] || (pair_i_[o] == new_i_[k] && pair_j_[o] < new_j_[k]))) ++o;
    if (o < pair_i_.size() && pair_i_[o] == new_i_[k] && pair_j_[o] == new_j_[k]) {
      new_xi_[k] = pair_xi_[o];
      new_touch_[k] = pair_touch_[o];
    }
  }
  pair_i_.swap(new_i_);
  pair_j_.swap(new_j_);
  pair_xi_.swap(new_xi_);
  pair_touch_.swap(new_touch_);
  ref_x_ = p_.x;
  ref_y_ = p_.y;
  set_trapezoids();
  split_work();
}

void Engine::set_trapezoids() {
  const ContactLaw& law = cfg_.law;
  const double dt = cfg_.dt;
  // Normal: 1/m_i (+ 1/m_j); tangential adds r^2 / I of each body (contact.hpp).
  auto inv_t = [&](std::size_t i) { return p_.inv_m[i] + p_.r[i] * p_.r[i] * p_.inv_i[i]; };
  wall_trap_.resize(p_.size());
  for (std::size_t i = 0; i < p_.size(); ++i)
    wall_trap_[i] = {trapezoid_factor(law, dt, p_.inv_m[i]), trapezoid_factor(law, dt, inv_t(i))};
  pair_trap_.resize(pair_i_.size());
  for (std::size_t k = 0; k < pair_i_.size(); ++k) {
    const std::uint32_t i = pair_i_[k], j = pair_j_[k];
    pair_trap_[k] = {trapezoid_factor(law, dt, p_.inv_m[i] + p_.inv_m[j]),
                     trapezoid_factor(law, dt, inv_t(i) + inv_t(j))};
  }
}

void Engine::split_work() {
  const std::size_t n = p_.size(), npairs = pair_i_.size();
  const auto nthreads = static_cast<std::size_t>(cfg_.threads);
  shares_.assign(nthreads, Share{});
  // Balance the measured cost of a step: a pair (sqrt, contact law) costs about 0.7 of a
  // particle's body forces plus integration (perf on the paper scene).
  constexpr double pair_cost = 0.7;
  const double total = static_cast<double>(n) + pair_cost * static_cast<double>(npairs);
  std::size_t i = 0, k = 0;
  double done = 0.0;
  for (std::size_t t = 0; t < nthreads; ++t) {
    Share& sh = shares_[t];
    sh.p0 = i;
    sh.k0 = k;
    const double target = total * static_cast<double>(t + 1) / static_cast<double>(nthreads);
    while (i < n && (t + 1 == nthreads || done < target)) {
      std::size_t k_end = k;
      while (k_end < npairs && pair_i_[k_end] == i) ++k_end;
      done += 1.0 + pair_cost * static_cast<double>(k_end - k);
      k = k_end;
      ++i;
    }
    sh.p1 = i;
    sh.k1 = k;
    sh.lo = sh.p0;
    sh.hi = sh.p1;
    for (std::size_t q = sh.k0; q < sh.k1; ++q) sh.hi = std::max<std::size_t>(sh.hi, pair_j_[q] + 1);
  }
}

namespace {

// A sense-reversing spin barrier. libgomp's barrier sleeps in the kernel (a futex call per
// barrier, ~1 us, several per step): spinning keeps a 2-thread step near its compute
// time. After a while it yields, so an oversubscribed machine still makes progress.
class SpinBarrier {
 public:
  explicit SpinBarrier(int n) : n_(n) {}
  void wait() {
    const unsigned gen = generation_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) == n_ - 1) {
      count_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
      return;
    }
    for (long spins = 0; generation_.load(std::memory_order_acquire) == gen; ++spins) {
      if (spins > 20000)
        std::this_thread::yield();
      else
        __builtin_ia32_pause();
    }
  }

 private:
  const int n_;
  std::atomic<int> count_{0};
  std::atomic<unsigned> generation_{0};
};

}  // namespace

LIQUEFY_DEM_CLONES void Engine::body_forces(std::size_t first, std::size_t last, double t, double* __restrict fx,
                                            double* __restrict fy, double* __restrict tq, Overlap& bad) {
  const double dt = cfg_.dt, g = cfg_.gravity;
  const ContactLaw law = cfg_.law;
  const double rho_w_g_l = cfg_.fluid_density * g * cfg_.thickness;
  const double offset = wall_offset_at(t), vwall = wall_velocity_at(t);
  const double x_left = offset, x_right = cfg_.box.width + offset;
  const double v_floor = cfg_.box.floor_moves ? vwall : 0.0;
  const bool lateral = cfg_.box.lateral_walls, floor = cfg_.box.floor;
  const bool wet = cfg_.water_level.has_value();
  const double level = wet ? *cfg_.water_level : 0.0;
  const Body* __restrict body = body_.data();
  const double* __restrict mass = p_.m.data();
  for (std::size_t i = first; i < last; ++i) {
    const Body& b = body[i];
    const double r = b.r, xi = b.x, yi = b.y;
    // Summed in registers, in the order the terms come (the same bits as into memory).
    double fxi = 0.0, fyi = 0.0, tqi = 0.0;
    fyi -= mass[i] * g;
    if (wet) {
      const double depth = level - (yi - r);
      if (depth >= 2.0 * r)
        fyi += rho_w_g_l * pi * r * r;
      else if (depth > 0.0)
        fyi += rho_w_g_l * physics::immersed_volume(physics::Shape::disc(r), depth);
    }
    double* hist = &wall_xi_[3 * i];
    std::uint8_t touch = 0;
    const double spin = b.spin_r;
    const Trapezoid trap = wall_trap_[i];
    // A wall is a body of infinite mass that does not rotate: same law as grain-grain.
    auto wall = [&](int which, double nx, double ny, double delta, double vrx, double vry) {
      double& h = hist[which];
      if (delta <= 0.0) {
        h = 0.0;
        return;
      }
      touch = static_cast<std::uint8_t>(touch | (1u << which));
      if (delta > cfg_.max_overlap * r && bad.particle < 0) [[unlikely]]
        bad = {static_cast<long>(i), delta / r, cfg_.max_overlap,
               which == 2   ? "overlap with the floor"
               : which == 0 ? "overlap with the left wall"
                            : "overlap with the right wall"};
      const ContactForce f = contact_force(law, nx, ny, delta, vrx, vry, spin, dt, trap, h);
      fxi += f.fx;
      fyi += f.fy;
      tqi += r * f.ft;
    };
    if (lateral) {
      wall(0, -1.0, 0.0, r - (xi - x_left), b.vx - vwall, b.vy);
      wall(1, 1.0, 0.0, r - (x_right - xi), b.vx - vwall, b.vy);
    }
    if (floor) wall(2, 0.0, -1.0, r - yi, b.vx - v_floor, b.vy);
    wall_touch_[i] = touch;
    fx[i] = fxi;
    fy[i] = fyi;
    tq[i] = tqi;
  }
}

namespace {

// Kept out of the pair loop: the message's strings would otherwise be built in its body.
[[gnu::cold, gnu::noinline]] void overlap_of_pair(std::uint32_t i, std::uint32_t j, double ri, double rj, double delta,
                                                  double max_overlap, long& particle, double& ratio, double& limit,
                                                  std::string& what) {
  const bool i_small = ri <= rj;
  particle = static_cast<long>(i_small ? i : j);
  ratio = delta / std::min(ri, rj);
  limit = max_overlap;
  what = "overlap with particle " + std::to_string(i_small ? j : i);
}

}  // namespace

LIQUEFY_DEM_CLONES void Engine::pair_forces(std::size_t first, std::size_t last, double* __restrict fx,
                                            double* __restrict fy, double* __restrict tq, Overlap& bad) {
  const double dt = cfg_.dt;
  const ContactLaw law = cfg_.law;
  const double max_overlap = cfg_.max_overlap;
  const Body* __restrict body = body_.data();
  const std::uint32_t* __restrict pi = pair_i_.data();
  const std::uint32_t* __restrict pj = pair_j_.data();
  double* __restrict pxi = pair_xi_.data();
  std::uint8_t* __restrict touch = pair_touch_.data();
  const Trapezoid* __restrict trap = pair_trap_.data();
  // The list is sorted by i and every j > i: particle i's force is summed in registers over
  // its run of pairs (in the same order as one at a time into memory: the same bits).
  std::size_t k = first;
  while (k < last) {
    const std::uint32_t i = pi[k];
    const Body bi = body[i];
    double fxi = fx[i], fyi = fy[i], tqi = tq[i];
    for (; k < last && pi[k] == i; ++k) {
      const std::uint32_t j = pj[k];
      const Body& bj = body[j];
      const double dx = bj.x - bi.x, dy = bj.y - bi.y;
      const double R = bi.r + bj.r;
      const double d2 = dx * dx + dy * dy;
      // A branch, not masks: evaluating the law for open pairs too (two divisions and a
      // square root each) measured slower than the mispredictions it saves.
      if (d2 >= R * R) {
        pxi[k] = 0.0;  // the contact opened: its history goes
        touch[k] = 0;
        continue;
      }
      const double d = std::sqrt(d2);
      const double nx = dx / d, ny = dy / d, delta = R - d;
      if (delta > max_overlap * std::min(bi.r, bj.r) && bad.particle < 0) [[unlikely]]
        overlap_of_pair(i, j, bi.r, bj.r, delta, max_overlap, bad.particle, bad.ratio, bad.limit, bad.what);
      touch[k] = 1;
      const ContactForce f =
          contact_force(law, nx, ny, delta, bi.vx - bj.vx, bi.vy - bj.vy, bi.spin_r + bj.spin_r, dt, trap[k], pxi[k]);
      fxi += f.fx;
      fyi += f.fy;
      fx[j] -= f.fx;
      fy[j] -= f.fy;
      tqi += bi.r * f.ft;
      tq[j] += bj.r * f.ft;
    }
    fx[i] = fxi;
    fy[i] = fyi;
    tq[i] = tqi;
  }
}

void Engine::mirror_bodies(std::size_t first, std::size_t last) {
  for (std::size_t i = first; i < last; ++i)
    body_[i] = {p_.x[i], p_.y[i], p_.vx[i], p_.vy[i], p_.w[i] * p_.r[i], p_.r[i], 0.0, 0.0};
}

LIQUEFY_DEM_CLONES double Engine::integrate(std::size_t first, std::size_t last, const double* __restrict f,
                                            Overlap& bad) {
  const std::size_t n = p_.size();
  const double dt = cfg_.dt;
  double* __restrict x = p_.x.data();
  double* __restrict y = p_.y.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict w = p_.w.data();
  const double* __restrict r = p_.r.data();
  const double* __restrict inv_m = p_.inv_m.data();
  const double* __restrict inv_i = p_.inv_i.data();
  const double* __restrict rx = ref_x_.data();
  const double* __restrict ry = ref_y_.data();
  Body* __restrict body = body_.data();
  double max_disp2 = 0.0;
  bool jumped = false;
  for (std::size_t i = first; i < last; ++i) {
    const double vxi = vx[i] + f[i] * inv_m[i] * dt;
    const double vyi = vy[i] + f[n + i] * inv_m[i] * dt;
    const double wi = w[i] + f[2 * n + i] * inv_i[i] * dt;
    const double xi = x[i] + vxi * dt;
    const double yi = y[i] + vyi * dt;
    vx[i] = vxi;
    vy[i] = vyi;
    w[i] = wi;
    x[i] = xi;
    y[i] = yi;
    body[i] = {xi, yi, vxi, vyi, wi * r[i], r[i], 0.0, 0.0};
    const double step2 = (vxi * vxi + vyi * vyi) * dt * dt;
    jumped |= step2 > 0.25 * r[i] * r[i];
    const double ddx = xi - rx[i], ddy = yi - ry[i];
    const double d2 = ddx * ddx + ddy * ddy;
    max_disp2 = std::max(max_disp2, d2 == d2 ? d2 : INFINITY);  // NaN: infinitely far
  }
  if (jumped && bad.particle < 0) [[unlikely]] {  // the first such particle, as one at a time would find it
    for (std::size_t i = first; i < last; ++i) {
      const double step2 = (vx[i] * vx[i] + vy[i] * vy[i]) * dt * dt;
      if (step2 > 0.25 * r[i] * r[i]) {
        bad = {static_cast<long>(i), std::sqrt(step2) / r[i], 0.5, "displacement in one step"};
        break;
      }
    }
  }
  return max_disp2;
}

// Ends a step on one thread: the clock, the instability checks, a rebuild if needed.
std::optional<Instability> Engine::end_step(double max_disp2, const Overlap& bad) {
  ++step_;
  t_ = static_cast<double>(step_) * cfg_.dt;  // not summed: no drift over 1e7 steps
  if (bad.particle >= 0)
    return Instability{bad.what + " of " + fmt(bad.ratio, 3) + " r exceeds " + fmt(bad.limit) +
                           " r (time step too large, or grains too soft?)",
                       step_, t_, bad.particle};
  if (!std::isfinite(max_disp2)) {
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (!std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]))
        return Instability{"non-finite position", step_, t_, static_cast<long>(i)};
  }
  if (needs_rebuild(max_disp2)) rebuild_neighbours();
  return std::nullopt;
}

std::optional<Instability> Engine::advance(long nsteps) {
  const std::size_t n = p_.size();
  if (ref_x_.size() != n) {
    // Particles were edited (mutable_particles): size the buffers, keep wall springs.
    wall_xi_.resize(3 * n, 0.0);
    wall_touch_.resize(n, 0);
    for (auto& b : fbuf_) b.assign(3 * n, 0.0);
    rebuild_neighbours();
  }
  body_.resize(n);
  mirror_bodies(0, n);
  const int nthreads = cfg_.threads;
  std::optional<Instability> failure;

  if (nthreads == 1) {  // no OpenMP team: its barriers cost a system call each
    double* f = fbuf_[0].data();
    for (long s = 0; s < nsteps && !failure; ++s) {
      Overlap bad;
      body_forces(0, n, t_, f, f + n, f + 2 * n, bad);
      pair_forces(0, pair_i_.size(), f, f + n, f + 2 * n, bad);
      const double disp2 = integrate(0, n, f, bad);
      failure = end_step(disp2, bad);
    }
    return failure;
  }

  // What each thread reports of a step, on its own cache line (no false sharing), twice:
  // by step parity, so a thread may start step s + 1 while another still reads step s.
  struct alignas(64) Report {
    double disp2 = 0.0;
    Overlap bad;
  };
  std::vector<std::array<Report, 2>> reports(static_cast<std::size_t>(nthreads));
  SpinBarrier barrier(nthreads);
  bool stop = false;
  const long step0 = step_;
#pragma omp parallel num_threads(nthreads)
  {
    const auto me = static_cast<std::size_t>(omp_get_thread_num());
    double* f = fbuf_[me].data();
    for (long s = 0; s < nsteps; ++s) {
      const Share sh = shares_[me];  // re-read each step: a rebuild re-splits the work
      Report& mine = reports[me][s & 1];
      for (std::size_t c = 0; c < 3; ++c) std::fill(f + c * n + sh.lo, f + c * n + sh.hi, 0.0);
      mine.bad = Overlap{};
      // The clock from the step count: thread 0 advances t_ while others start the next step.
      body_forces(sh.p0, sh.p1, static_cast<double>(step0 + s) * cfg_.dt, f, f + n, f + 2 * n, mine.bad);
      pair_forces(sh.k0, sh.k1, f, f + n, f + 2 * n, mine.bad);
      barrier.wait();
      // Add the other threads' forces on my particles, in thread order (reproducible sums).
      for (std::size_t u = 0; u < shares_.size(); ++u) {
        if (u == me) continue;
        const std::size_t lo = std::max(sh.p0, shares_[u].lo), hi = std::min(sh.p1, shares_[u].hi);
        const double* g = fbuf_[u].data();
        for (std::size_t c = 0; c < 3; ++c)
          for (std::size_t i = lo; i < hi; ++i) f[c * n + i] += g[c * n + i];
      }
      mine.disp2 = integrate(sh.p0, sh.p1, f, mine.bad);
      barrier.wait();
      // Every thread reads all reports and reaches the same verdict. Only a rebuild or an
      // instability needs a third barrier: the common step goes on without one.
      double disp2 = 0.0;
      const Overlap* first_bad = nullptr;
      for (const auto& r : reports) {
        disp2 = std::max(disp2, r[s & 1].disp2 == r[s & 1].disp2 ? r[s & 1].disp2 : INFINITY);
        if (!first_bad && r[s & 1].bad.particle >= 0) first_bad = &r[s & 1].bad;
      }
      if (first_bad || needs_rebuild(disp2)) {
        if (me == 0) {
          failure = end_step(disp2, first_bad ? *first_bad : Overlap{});
          stop = failure.has_value();
        }
        barrier.wait();  // every thread sees `stop` and the rebuilt list
        if (stop) break;
      } else if (me == 0) {
        end_step(disp2, Overlap{});  // only the clock moves
      }
    }
  }
  return failure;
}

double Engine::kinetic_energy(std::size_t first, std::size_t last) const {
  double e = 0.0;
  for (std::size_t i = first; i < std::min(last, p_.size()); ++i) {
    e += 0.5 * p_.m[i] * (p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i]);
    if (p_.inv_i[i] > 0.0) e += 0.5 * p_.w[i] * p_.w[i] / p_.inv_i[i];
  }
  return e;
}

double Engine::potential_energy() const {
  double e = 0.0;
  const double k = cfg_.law.k;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    e += p_.m[i] * cfg_.gravity * p_.y[i];
    const double r = p_.r[i];
    const double off = wall_offset();
    for (double delta :
         {cfg_.box.lateral_walls ? r - (p_.x[i] - off) : 0.0,
          cfg_.box.lateral_walls ? r - (cfg_.box.width + off - p_.x[i]) : 0.0, cfg_.box.floor ? r - p_.y[i] : 0.0})
      if (delta > 0.0) e += 0.5 * k * delta * delta;
  }
  for (std::size_t q = 0; q < pair_i_.size(); ++q) {
    const auto i = pair_i_[q], j = pair_j_[q];
    const double d = std::hypot(p_.x[j] - p_.x[i], p_.y[j] - p_.y[i]);
    const double delta = p_.r[i] + p_.r[j] - d;
    if (delta > 0.0) e += 0.5 * k * delta * delta;
  }
  return e;
}

std::optional<double> Engine::tangential_spring(std::size_t i, std::size_t j) const {
  if (i > j) std::swap(i, j);
  // The list is sorted by (i, j).
  std::size_t lo = 0, hi = pair_i_.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (pair_i_[mid] < i || (pair_i_[mid] == i && pair_j_[mid] < j))
      lo = mid + 1;
    else
      hi = mid;
  }
  if (lo < pair_i_.size() && pair_i_[lo] == i && pair_j_[lo] == j) return pair_xi_[lo];
  return std::nullopt;
}

long Engine::touching_pair_count() const {
  return static_cast<long>(std::count(pair_touch_.begin(), pair_touch_.end(), std::uint8_t{1}));
}

std::vector<int> Engine::contact_counts() const {
  std::vector<int> c(p_.size(), 0);
  for (std::size_t q = 0; q < pair_i_.size(); ++q)
    if (pair_touch_[q]) ++c[pair_i_[q]], ++c[pair_j_[q]];
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (int w = 0; w < 3; ++w) c[i] += (wall_touch_[i] >> w) & 1u;
  return c;
}

namespace {

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void put_vec(std::ostream& out, const std::vector<T>& v) {
  put(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void get(std::istream& in, T& v) {
  if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw std::runtime_error("truncated engine state");
}
template <class T>
void get_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t size = 0;
  get(in, size);
  if (size > (1ull << 32)) throw std::runtime_error("corrupt engine state");
  v.resize(size);
  if (!in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(size * sizeof(T))))
    throw std::runtime_error("truncated engine state");
}

}  // namespace

namespace {
// The drive's plain part, laid out as the checkpoints have held it since before records (the
// record itself is input, not state).
struct SavedDrive {
  double amplitude, omega, t0;
  bool active;
};
}  // namespace

void Engine::save(std::ostream& out) const {
  put(out, t_);
  put(out, step_);
  put(out, rebuilds_);
  put(out, skin_);  // sets when the list is rebuilt, hence how pairs split between threads
  SavedDrive drive;
  std::memset(&drive, 0, sizeof drive);  // its padding bytes too: a checkpoint's bytes are its state
  drive.amplitude = cfg_.shaking.amplitude, drive.omega = cfg_.shaking.omega, drive.t0 = cfg_.shaking.t0;
  drive.active = cfg_.shaking.active;
  put(out, drive);
  put(out, static_cast<std::uint8_t>(cfg_.water_level.has_value()));
  put(out, cfg_.water_level.value_or(0.0));
  for (const auto* v : {&p_.x, &p_.y, &p_.vx, &p_.vy, &p_.w, &p_.r, &p_.m, &p_.inv_m, &p_.inv_i, &p_.density})
    put_vec(out, *v);
  put_vec(out, pair_i_);
  put_vec(out, pair_j_);
  put_vec(out, pair_xi_);
  put_vec(out, pair_touch_);
  put_vec(out, wall_xi_);
  put_vec(out, wall_touch_);
  put_vec(out, ref_x_);
  put_vec(out, ref_y_);
}

void Engine::load(std::istream& in) {
  get(in, t_);
  get(in, step_);
  get(in, rebuilds_);
  get(in, skin_);
  SavedDrive drive{};
  get(in, drive);
  cfg_.shaking.amplitude = drive.amplitude, cfg_.shaking.omega = drive.omega, cfg_.shaking.t0 = drive.t0;
  cfg_.shaking.active = drive.active;
  std::uint8_t wet = 0;
  double level = 0.0;
  get(in, wet);
  get(in, level);
  cfg_.water_level = wet ? std::optional<double>(level) : std::nullopt;
  for (auto* v : {&p_.x, &p_.y, &p_.vx, &p_.vy, &p_.w, &p_.r, &p_.m, &p_.inv_m, &p_.inv_i, &p_.density})
    get_vec(in, *v);
  get_vec(in, pair_i_);
  get_vec(in, pair_j_);
  get_vec(in, pair_xi_);
  get_vec(in, pair_touch_);
  get_vec(in, wall_xi_);
  get_vec(in, wall_touch_);
  get_vec(in, ref_x_);
  get_vec(in, ref_y_);
  const std::size_t n = p_.size();
  if (wall_xi_.size() != 3 * n || wall_touch_.size() != n || ref_x_.size() != n)
    throw std::runtime_error("inconsistent engine state");
  fbuf_.assign(static_cast<std::size_t>(cfg_.threads), std::vector<double>(3 * n, 0.0));
  set_trapezoids();
  split_work();
}

}  // namespace liquefy::dem
