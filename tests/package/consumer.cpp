// Ten lines against the installed liquefy: a scene's H.L. threshold and its isostatic depth.
#include <cstdio>

#include "liquefy/io/scene_reader.hpp"
#include "liquefy/physics/thresholds.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const auto loaded = liquefy::io::load_scene(argv[1]);
  const auto& s = loaded.scene;
  const auto t =
      liquefy::physics::compute_thresholds(s.medium, s.intruder.shape, s.intruder.density, s.intruder.initial_depth);
  const auto r = liquefy::sinking::run_sink(s, loaded.solver);
  std::printf("gamma_hl %.6g h_eq %.6g version %s\n", t.gamma_hl, r.h_eq.value_or(-1), LIQUEFY_VERSION);
}
