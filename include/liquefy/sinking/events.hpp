// The events of a Schedule, defined once for every integrator: settling, full immersion and
// the layer bottom. The ODE drivers (CVODE and ARKODE, GSL and the fixed-step methods) locate
// them as functions of the state crossing zero downward; the exact solutions (closed form,
// overdamped travel time) place them on their curve. Which of them end a run, with what status,
// and a start already past one are decided here too. SI units (m, s).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>

#include "liquefy/sinking/integrator.hpp"

namespace liquefy::sinking {

// In the order that decides which one ends a run where two fall on one instant.
enum class Event { settled, bottom, full_immersion };
inline constexpr std::size_t n_events = 3;
inline constexpr std::array<Event, n_events> all_events{Event::settled, Event::bottom, Event::full_immersion};

// h0 within this fraction of the intruder height of h_eq: already settled, nothing to integrate.
inline constexpr double at_rest_fraction = 1e-14;

class ScheduleEvents {
 public:
  ScheduleEvents(const SinkingProblem& problem, const Schedule& schedule);

  // Whether the run watches for `e`: settling with a settle_tolerance and an equilibrium, full
  // immersion from above the top, the bottom where the layer has one.
  [[nodiscard]] bool watched(Event e) const { return watched_[static_cast<std::size_t>(e)]; }
  // The event function at state y (h and, for the inertial model, v), positive before the
  // event: settled when |h - h_eq| and, for the inertial model (the only one whose state holds
  // a velocity), tau |v| are within settle_tolerance |h0 - h_eq| (an overshooting intruder
  // passes the band fast and is not settled); continuous, so a solver can locate it.
  [[nodiscard]] double g(Event e, const double* y) const;
  // Whether meeting `e` ends the run: settling and the bottom always, full immersion where
  // the schedule stops there (sinking through, no layer bottom); else it is only recorded.
  [[nodiscard]] bool ends_run(Event e) const;
  // The status a run that `e` ends has.
  [[nodiscard]] static IntegrationStatus status(Event e);
  // Records `e` met at t in `out`: its time (the first full immersion only), and the status
  // where it ends the run.
  void mark(Event e, double t, IntegrationResult& out) const;
  // The event that ends the run at t = 0, if one does: already settled (at_rest), or fully
  // immersed from the start where that ends it.
  [[nodiscard]] std::optional<Event> ends_at_start() const;
  // Before the first step: full immersion at t = 0 where h0 >= H; true where the run ends at
  // t = 0 (ends_at_start), with its status set.
  bool start(IntegrationResult& out) const;
  // m, the depth at which a first-order model (whose h' is a function of h: the distance alone
  // decides) settles, approaching h_eq from the side `dir` (+1: from above, sinking).
  [[nodiscard]] double settle_depth(double dir) const;
  // h0 is h_eq to within at_rest_fraction of the height (needs an equilibrium).
  [[nodiscard]] bool at_rest() const { return at_rest_; }
  [[nodiscard]] double height() const { return height_; }

 private:
  const SinkingProblem* problem_;
  const Schedule* schedule_;
  double height_ = 0.0;
  bool at_rest_ = false;
  std::array<bool, n_events> watched_{};
};

// Where a first-order model's run stops on its monotone path from h0 towards `limit` (h_eq,
// or +inf sinking through), for the exact solutions that know the travel time
// time_from_h0(h) (s) to any depth on the path: the first event that ends the run, else
// t_end; and the full immersion met on the way.
struct PathStop {
  double t = 0.0;                          // s
  double h = 0.0;                          // m, the event's depth; NaN: t_end, to evaluate
  std::optional<Event> event;              // none: the schedule's end
  std::optional<double> t_full_immersion;  // s
};

template <class TimeFromH0>
PathStop stop_on_path(const ScheduleEvents& ev, const Schedule& s, double limit, double dir, TimeFromH0 time_from_h0) {
  const double h0 = s.h0, H = ev.height();
  PathStop r{s.t_end, std::numeric_limits<double>::quiet_NaN(), std::nullopt, std::nullopt};
  if (h0 >= H) r.t_full_immersion = 0.0;
  if (const auto e = ev.ends_at_start()) {
    r.t = 0.0, r.h = h0, r.event = e;
    return r;
  }
  // Whether depth x lies strictly on the way from h0 to the end of the path.
  auto on_path = [&](double x) { return dir * (x - h0) >= 0.0 && dir * (limit - x) > 0.0; };
  auto stop_at = [&](Event e, double t, double h) {
    if (t <= r.t) r.t = t, r.h = h, r.event = e;
  };
  if (ev.watched(Event::settled))
    if (const double h_s = ev.settle_depth(dir); on_path(h_s)) stop_at(Event::settled, time_from_h0(h_s), h_s);
  if (ev.watched(Event::bottom) && on_path(*s.bottom_depth))
    stop_at(Event::bottom, time_from_h0(*s.bottom_depth), *s.bottom_depth);
  if (ev.watched(Event::full_immersion) && on_path(H)) {
    const double t_full = time_from_h0(H);
    if (ev.ends_run(Event::full_immersion)) stop_at(Event::full_immersion, t_full, H);
    if (t_full <= r.t) r.t_full_immersion = t_full;
  }
  return r;
}

}  // namespace liquefy::sinking
