#include "liquefy/sinking/events.hpp"

#include <algorithm>
#include <cmath>

namespace liquefy::sinking {

ScheduleEvents::ScheduleEvents(const SinkingProblem& problem, const Schedule& schedule)
    : problem_(&problem), schedule_(&schedule), height_(physics::shape_height(problem.p.shape)) {
  const auto& heq = problem.p.h_eq;
  at_rest_ = heq && std::abs(*heq - schedule.h0) <= at_rest_fraction * height_;
  watched_[static_cast<std::size_t>(Event::settled)] = schedule.settle_tolerance && heq;
  watched_[static_cast<std::size_t>(Event::full_immersion)] = schedule.h0 < height_;
  watched_[static_cast<std::size_t>(Event::bottom)] = schedule.bottom_depth.has_value();
}

double ScheduleEvents::g(Event e, const double* y) const {
  const auto& p = problem_->p;
  const auto& s = *schedule_;
  switch (e) {
    case Event::settled: {
      if (!watched(e)) return 1.0;
      double dist = std::abs(*p.h_eq - y[0]);
      if (model_dimension(problem_->model) == 2) dist = std::max(dist, std::abs(y[1]) * p.tau);
      return dist / std::abs(*p.h_eq - s.h0) - *s.settle_tolerance;
    }
    case Event::full_immersion: return height_ - y[0];
    case Event::bottom: return s.bottom_depth ? *s.bottom_depth - y[0] : 1.0;
  }
  return 1.0;
}

bool ScheduleEvents::ends_run(Event e) const { return e != Event::full_immersion || schedule_->stop_at_full_immersion; }

IntegrationStatus ScheduleEvents::status(Event e) {
  switch (e) {
    case Event::settled: return IntegrationStatus::settled;
    case Event::full_immersion: return IntegrationStatus::fully_immersed;
    case Event::bottom: return IntegrationStatus::reached_bottom;
  }
  return IntegrationStatus::failed;
}

void ScheduleEvents::mark(Event e, double t, IntegrationResult& out) const {
  switch (e) {
    case Event::settled: out.t_settled = t; break;
    case Event::full_immersion:
      if (!out.t_full_immersion) out.t_full_immersion = t;
      break;
    case Event::bottom: out.t_bottom = t; break;
  }
  if (ends_run(e)) out.status = status(e);
}

std::optional<Event> ScheduleEvents::ends_at_start() const {
  if (watched(Event::settled) && at_rest_) return Event::settled;
  if (schedule_->stop_at_full_immersion && schedule_->h0 >= height_) return Event::full_immersion;
  return std::nullopt;
}

bool ScheduleEvents::start(IntegrationResult& out) const {
  if (schedule_->h0 >= height_) out.t_full_immersion = 0.0;
  const auto e = ends_at_start();
  if (e) mark(*e, 0.0, out);
  return e.has_value();
}

double ScheduleEvents::settle_depth(double dir) const {
  const double h_eq = *problem_->p.h_eq;
  return h_eq - dir * *schedule_->settle_tolerance * std::abs(h_eq - schedule_->h0);
}

}  // namespace liquefy::sinking
