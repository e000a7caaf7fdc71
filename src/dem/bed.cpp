#include "liquefy/dem/bed.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <random>
#include <stdexcept>

#include "liquefy/core/error.hpp"
#include "liquefy/core/hash.hpp"
#include "liquefy/core/units.hpp"
#include "liquefy/physics/shape.hpp"

namespace liquefy::dem {

double DemScene::m_min() const { return grain_density * pi * r_min() * r_min() * l(); }

double DemScene::default_time_step() const {
  const double m_mean = grain_density * pi * grain_radius * grain_radius * l();
  return std::min(0.1 * contact_time(law(), m_mean), 0.5 * stability());
}

Problems DemScene::problems() const {
  Problems out;
  if (!(radius_sd < 1.0 / 3.0))
    out.push_back(
        {"", "radius_sd", "= " + fmt(radius_sd) + " violates 0 <= radius_sd < 1/3 (radii are clipped at 3 s.d.)"});
  if (box_width < 4.0 * grain_radius)
    out.push_back({"", "box_width", "= " + fmt(box_width) + " violates box_width >= 4 grain_radius"});
  if (2.0 * intruder_radius >= box_width)
    out.push_back(
        {"", "box_width",
         "= " + fmt(box_width) + " violates box_width > 2 x intruder radius = " + fmt(2.0 * intruder_radius)});
  if (time_step && *time_step > stability())
    out.push_back({"", "time_step",
                   "= " + fmt(*time_step) + " s exceeds the stability limit " + fmt(stability(), 3) +
                       " s (a lightest grain squeezed between two contacts: (k/m_eff) dt^2 + (nu/m_eff) dt < 2)"});
  if (packing_time_step && *packing_time_step > stability())
    out.push_back({"", "packing_time_step",
                   "= " + fmt(*packing_time_step) + " s exceeds the stability limit " + fmt(stability(), 3) + " s"});
  if (output_interval < dt())
    out.push_back(
        {"", "output_interval", "= " + fmt(output_interval) + " violates output_interval >= time_step = " + fmt(dt())});
  return out;
}

std::uint64_t DemScene::bed_key() const {
  // Every field the packing reads. The key starts from 1469598103934665603, FNV's offset basis
  // with its last digit lost when the key was first written: kept, since changing it would
  // make every stored bed and checkpoint foreign (the hash is as good from any start).
  constexpr std::uint64_t dem_key_start = 1469598103934665603ULL;
  const double fields[] = {grain_radius, radius_sd,    box_width,     l(),      stiffness,
                           damping,      packing_dt(), grain_density, friction, packing_rest_energy};
  return Fnv1a(dem_key_start).value(fields).value(count).value(seed).value(contact_scheme_version).digest();
}

std::uint64_t DemScene::run_key() const {
  const double fields[] = {intruder_radius, intruder_density, fluid_density,           output_interval,
                           accel_window,    rest_energy,      floor_moves ? 1.0 : 0.0, dt()};
  Fnv1a h(bed_key());
  h.value(fields);
  // Mixed only when not the default, so runs made before the key existed keep their key.
  if (settle_time != 5.0) h.value(settle_time);
  return h.digest();
}

double top_layer_height(const Particles& g, double box_width, double r_mean) {
  const auto ncol = static_cast<std::size_t>(std::max(1.0, std::floor(box_width / (2.0 * r_mean))));
  std::vector<double> top(ncol, -INFINITY);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const auto c =
        std::min(ncol - 1, static_cast<std::size_t>(std::max(0.0, g.x[i] / box_width * static_cast<double>(ncol))));
    top[c] = std::max(top[c], g.y[i]);
  }
  double sum = 0.0;
  std::size_t used = 0;
  for (double t : top)
    if (std::isfinite(t)) sum += t, ++used;
  return used ? sum / static_cast<double>(used) : 0.0;
}

std::optional<double> surface_beside(const Particles& g, std::size_t b, double r_mean, double left, double right) {
  const double xb = g.x[b], rb = g.r[b], w = 2.0 * r_mean;
  const auto per_side = static_cast<std::size_t>(std::max(1.0, std::floor(2.0 * rb / w)));
  std::vector<double> top(2 * per_side, -INFINITY);  // left side's columns, then the right side's
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (i == b) continue;
    const double dx = g.x[i] - xb, d = std::abs(dx) - rb;  // distance beyond the intruder's side
    if (d < 0.0) continue;                                 // under or over the intruder
    const auto k = static_cast<std::size_t>(std::floor(d / w));
    if (k >= per_side) continue;
    double& t = top[(dx > 0.0 ? per_side : 0) + k];
    t = std::max(t, g.y[i]);
  }
  double sum = 0.0;
  std::size_t used = 0;
  for (std::size_t c = 0; c < top.size(); ++c) {
    const bool right_side = c >= per_side;
    const double outer = rb + static_cast<double>(c % per_side + 1) * w;  // the column's far edge from the axis
    const bool inside = right_side ? xb + outer <= right : xb - outer >= left;
    if (inside && std::isfinite(top[c])) sum += top[c], ++used;
  }
  if (!used) return std::nullopt;
  return sum / static_cast<double>(used);
}

double porosity_below(const Particles& g, double box_width, double level) {
  double area = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    area += physics::immersed_volume(physics::Shape::disc(g.r[i]), level - (g.y[i] - g.r[i]));
  return 1.0 - area / (box_width * level);
}

bool settle(Engine& engine, const DemScene& scene, double max_time, long& particle_steps,
            std::optional<Instability>& failure, std::optional<std::size_t> watch, double watch_rest_energy,
            SettleEnergies* energies) {
  const auto& p = engine.particles();
  const double m_mean = scene.grain_density * pi * scene.grain_radius * scene.grain_radius * scene.l();
  const double threshold = packing_rest_energy * m_mean * 9.81 * scene.grain_radius * static_cast<double>(p.size());
  const long chunk = std::max(1L, static_cast<long>(std::round(1e-3 / engine.config().dt)));  // 1 ms
  const double t0 = engine.time(), t_end = t0 + max_time;
  while (engine.time() < t_end) {
    failure = engine.advance(chunk);
    particle_steps += chunk * static_cast<long>(p.size());
    if (failure) return false;
    const double grains_ke = engine.kinetic_energy(0, watch.value_or(p.size()));
    const double watched_ke = watch ? engine.kinetic_energy(*watch, *watch + 1) : 0.0;
    const double watched_threshold = watch ? watch_rest_energy * p.m[*watch] * 9.81 * p.r[*watch] : 0.0;
    if (energies) *energies = {grains_ke, threshold, watched_ke, watched_threshold, engine.time() - t0};
    if (grains_ke < threshold && (!watch || watched_ke < watched_threshold)) return true;
  }
  return false;
}

Bed pack_bed(const DemScene& s, int threads, const Progress& progress) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> radius(s.grain_radius, s.radius_sd * s.grain_radius);
  const double r_lo = s.r_min(), r_hi = s.grain_radius * (1.0 + 3.0 * s.radius_sd);
  const auto n_max = static_cast<int>(std::floor(s.box_width / (2.0 * s.grain_radius)));

  EngineConfig cfg;
  cfg.law = s.law();
  cfg.dt = s.packing_dt();
  cfg.thickness = s.l();
  cfg.box.width = s.box_width;
  cfg.threads = threads;

  Bed bed;
  Particles grains;
  double top = 0.0;  // lowest altitude free of particles
  std::optional<Engine> engine;
  while (static_cast<int>(grains.size()) < s.count) {
    // One row: 100 N_MAX candidates at one height, kept unless they overlap a kept one.
    const double y_row = top + 2.0 * s.grain_radius;
    std::vector<std::pair<double, double>> row;  // (x, r)
    for (int c = 0; c < 100 * n_max && static_cast<int>(grains.size() + row.size()) < s.count; ++c) {
      const double r = std::clamp(radius(rng), r_lo, r_hi);
      const double x = std::uniform_real_distribution<double>(r, s.box_width - r)(rng);
      const bool free =
          std::none_of(row.begin(), row.end(), [&](const auto& o) { return std::abs(o.first - x) < o.second + r; });
      if (free) row.emplace_back(x, r);
    }
    Particles next = engine ? engine->particles() : grains;
    for (const auto& [x, r] : row) next.add(x, y_row, r, s.grain_density, s.l());
    for (auto& v : next.vx) v = 0.0;
    for (auto& v : next.vy) v = 0.0;
    for (auto& w : next.w) w = 0.0;
    engine.emplace(cfg, std::move(next));
    std::optional<Instability> failure;
    const bool rest = settle(*engine, s, 2.0, bed.particle_steps, failure);
    if (failure) throw NumericalError("dem", "pack bed", "unstable", failure->t, failure->str());
    if (!rest) {
      ++bed.unrested_rows;
      bed.notes.push_back("a packing row did not come to rest within 2 s");
    }
    grains = engine->particles();
    top = 0.0;
    for (std::size_t i = 0; i < grains.size(); ++i) top = std::max(top, grains.y[i] + grains.r[i]);
    bed.packing_time += engine->time();
    if (progress) progress("packing", bed.packing_time, static_cast<double>(grains.size()) / s.count);
  }
  bed.grains = std::move(grains);
  bed.water_level = top_layer_height(bed.grains, s.box_width, s.grain_radius);
  bed.porosity = porosity_below(bed.grains, s.box_width, bed.water_level);
  return bed;
}

namespace {
constexpr std::uint64_t bed_magic = 0x316465622d71696cull;  // "liq-bed1"
}

void save_bed(std::ostream& out, const Bed& bed) {
  out.write(reinterpret_cast<const char*>(&bed_magic), sizeof bed_magic);
  for (double v : {bed.water_level, bed.porosity, bed.packing_time})
    out.write(reinterpret_cast<const char*>(&v), sizeof v);
  out.write(reinterpret_cast<const char*>(&bed.particle_steps), sizeof bed.particle_steps);
  const std::uint64_t n = bed.grains.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  const auto& g = bed.grains;
  for (const auto* v : {&g.x, &g.y, &g.vx, &g.vy, &g.w, &g.r, &g.m, &g.inv_m, &g.inv_i, &g.density})
    out.write(reinterpret_cast<const char*>(v->data()), static_cast<std::streamsize>(n * sizeof(double)));
  // After the grains, so beds cached before it was recorded still load (as unknown).
  out.write(reinterpret_cast<const char*>(&bed.unrested_rows), sizeof bed.unrested_rows);
}

Bed load_bed(std::istream& in) {
  auto get = [&](auto& v) {
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw std::runtime_error("truncated bed file");
  };
  std::uint64_t magic = 0, n = 0;
  get(magic);
  if (magic != bed_magic) throw std::runtime_error("not a liquefy bed file");
  Bed bed;
  get(bed.water_level);
  get(bed.porosity);
  get(bed.packing_time);
  get(bed.particle_steps);
  get(n);
  if (n > 100000000ull) throw std::runtime_error("corrupt bed file");
  auto& g = bed.grains;
  g.resize(n);
  for (auto* v : {&g.x, &g.y, &g.vx, &g.vy, &g.w, &g.r, &g.m, &g.inv_m, &g.inv_i, &g.density})
    if (!in.read(reinterpret_cast<char*>(v->data()), static_cast<std::streamsize>(n * sizeof(double))))
      throw std::runtime_error("truncated bed file");
  if (!in.read(reinterpret_cast<char*>(&bed.unrested_rows), sizeof bed.unrested_rows))
    bed.unrested_rows = -1;
  else if (bed.unrested_rows < 0)
    throw std::runtime_error("corrupt bed file");
  if (bed.unrested_rows > 0)
    bed.notes.push_back(std::to_string(bed.unrested_rows) + " packing row(s) did not come to rest within 2 s");
  return bed;
}

}  // namespace liquefy::dem
