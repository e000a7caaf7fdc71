// `liquefy thresholds SCENE`: the analytic regime boundaries and, with shaking, the regime.
#include <ostream>

#include "commands.hpp"
#include "liquefy/io/output.hpp"
#include "liquefy/motion/intensity.hpp"
#include "liquefy/physics/thresholds.hpp"

namespace liquefy::cli {
namespace {

// Where the shaking came from when it is not a sine: a record (its peak, and how long and
// how often it exceeds each boundary: motion::threshold_exposure, as `motion --scene`
// reports it), or an engineer's PGA and PGV (the sine they imply).
void print_shaking_source(std::ostream& out, const io::LoadedScene& loaded, const physics::Thresholds& t) {
  if (!loaded.implied_sine_note.empty()) out << "implied       " << loaded.implied_sine_note << "\n";
  if (!loaded.record) return;
  const auto& r = *loaded.record;
  const auto& m = r.prepared.motion;
  out << "record        " << r.path << ": PGA " << fmt(r.pga / standard_gravity, 4) << " g, PGV " << fmt(r.pgv, 4)
      << " m/s, " << fmt(m.duration(), 4) << " s (window " << r.prepared.window << ", scale x " << fmt(r.prepared.factor, 4)
      << "); the regime is the peak's\n";
  for (const auto& l : motion::threshold_exposure(m, t))
    out << "  " << l.name << std::string(14 - std::string(l.name).size(), ' ') << fmt(l.gamma, 4) << " g: |a| above it for "
        << fmt(l.e.time_above, 4) << " s, " << l.e.exceedances << " exceedances (" << fmt(l.e.cycles) << " cycles)\n";
}

void add_shaking_source_json(io::JsonObject& j, const io::LoadedScene& loaded, const physics::Thresholds& t) {
  if (!loaded.implied_sine_note.empty())
    j.add("implied_amplitude", loaded.scene.shaking->amplitude).add("implied_frequency", loaded.scene.shaking->frequency);
  if (!loaded.record) return;
  const auto& r = *loaded.record;
  j.add("record", r.path).add("pgv", r.pgv).add("record_duration", r.prepared.motion.duration()).add("scale", r.prepared.factor);
  const auto levels = motion::threshold_exposure(r.prepared.motion, t);
  for (const auto& [key, l] : {std::pair{"hl", levels[0]}, std::pair{"gel", levels[1]}})
    j.add(std::string("time_above_") + key, l.e.time_above).add(std::string("exceedances_") + key, l.e.exceedances)
        .add(std::string("cycles_") + key, l.e.cycles);
}

}  // namespace

void setup_thresholds(CLI::App& app, ThresholdsOptions& opts) {
  auto* cmd = app.add_subcommand("thresholds", "rho_eff and the rigid / H.L. / G.E.L. boundaries of a scene");
  add_scene_args(*cmd, opts.scene);
  add_motion_arg(*cmd, opts.motion);
}

int run_thresholds(const ThresholdsOptions& opts, std::ostream& out) {
  const auto loaded = load(opts.scene, opts.motion);
  const auto& s = loaded.scene;
  const auto t = physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const double g = standard_gravity;

  if (opts.scene.json) {
    io::JsonObject j;
    j.add("scene", loaded.source).add("saturated", s.medium.saturated).add("rho_eff", t.rho_eff)
        .add("gamma_hl", t.gamma_hl).add("gamma_gel", t.gamma_gel).add("gamma_gel_immersed", t.gamma_gel_immersed)
        .add("pga_hl", t.gamma_hl * g).add("pga_gel", t.gamma_gel * g).add("pga_gel_immersed", t.gamma_gel_immersed * g);
    if (s.shaking) {
      const auto m = physics::regime_margin(s.shaking->gamma(), t);
      j.add("gamma", s.shaking->gamma()).add("pga", s.shaking->pga())
          .add("regime", std::string(physics::regime_names.name(m.regime)))
          .add("nearest_boundary", std::string(m.nearest)).add("margin", m.margin);
      add_shaking_source_json(j, loaded, t);
    }
    out << j.str() << "\n";
    return 0;
  }

  auto row = [&](const char* name, double gamma, const char* what) {
    out << "  " << name << std::string(14 - std::string(name).size(), ' ') << fmt(gamma, 4)
        << std::string(10 - std::min<std::size_t>(9, fmt(gamma, 4).size()), ' ') << "PGA " << fmt(gamma * g, 4)
        << " m/s^2 = " << fmt(gamma, 4) << " g   " << what << "\n";
  };
  out << "scene         " << loaded.source << "\n";
  out << "medium        " << (s.medium.saturated ? "saturated" : "dry") << ", rho_eff = " << fmt(t.rho_eff)
      << " kg/m^3" << (s.medium.saturated ? "  (phi rho_w + (1 - phi) rho_s)" : "  (bulk: (1 - phi) rho_s)") << "\n";
  out << "boundaries (Gamma = PGA / g):\n";
  if (s.medium.saturated) {
    row("Gamma_HL", t.gamma_hl, "rigid | H.L.: mu (rho_s - rho_w) / rho_s");
    row("Gamma_GEL", t.gamma_gel, "H.L. | G.E.L., emerged intruder: mu");
    row("Gamma_GEL_im", t.gamma_gel_immersed, "H.L. | G.E.L., as immersed at rest: mu (1 - V_im(h0) rho_w / (V rho_B))");
    if (t.gamma_gel_immersed <= t.gamma_hl)
      out << "  no H.L. band: the medium goes from rigid straight to G.E.L.\n";
  } else {
    // eq. thresholddry: no water buoys grains or intruder, so all three boundaries are mu.
    row("Gamma_HL", t.gamma_hl, "rigid | G.E.L. (dry): mu");
    row("Gamma_GEL", t.gamma_gel, "rigid | G.E.L. (dry): mu");
    row("Gamma_GEL_im", t.gamma_gel_immersed, "rigid | G.E.L. (dry): mu, no buoyancy");
    out << "  dry: no H.L. band: rigid | G.E.L. at mu = " << fmt(s.medium.friction, 4) << "\n";
  }
  if (s.shaking) {
    const double gamma = s.shaking->gamma();
    const auto m = physics::regime_margin(gamma, t);
    out << "shaking       Gamma = " << fmt(gamma, 4) << " (PGA " << fmt(s.shaking->pga(), 4) << " m/s^2)\n";
    out << "regime        " << physics::regime_names.name(m.regime) << ", " << fmt(std::abs(m.margin), 3)
        << (m.margin >= 0 ? " above " : " below ") << m.nearest << " = " << fmt(m.boundary, 4) << "\n";
    print_shaking_source(out, loaded, t);
  } else {
    out << "shaking       none in the scene: add [shaking] amplitude and frequency for a regime\n";
  }
  return 0;
}

}  // namespace liquefy::cli
