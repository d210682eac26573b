#include "colav/sim/replan.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "colav/core/planner.hpp"

namespace colav::sim {

ReplanResult replan(const Recording& rec, const std::optional<core::Params>& params) {
  ReplanResult out;
  const core::Params first =
      params ? *params : (rec.params.empty() ? core::Params{} : rec.params.front());
  core::Planner planner(first);
  int in_force = 0;
  for (const RecordedCycle& c : rec.cycles) {
    if (!params && c.params_index != in_force &&
        c.params_index < static_cast<int>(rec.params.size())) {
      // In force from this cycle on.
      (void)planner.setParams(rec.params[static_cast<size_t>(c.params_index)]);
      in_force = c.params_index;
    }
    const core::StepResult& r =
        planner.step(c.frame.stamp_s, c.frame.scan, c.frame.pose, c.frame.velocity, c.target);
    // A person drove this cycle: the planner capped their command, and that became its command
    // in flight, as then.
    if (c.teleop_wanted) (void)planner.limit(c.frame.pose, c.frame.velocity, *c.teleop_wanted);
    ReplanCycle k;
    k.stamp = c.frame.stamp_s;
    k.recorded = c.planner_command;
    k.recorded_outcome = c.outcome;
    k.replanned = r.command;
    k.replanned_outcome = r.outcome;
    if (r.outcome != core::Outcome::kDriving) k.message = r.message;
    out.cycles.push_back(k);
  }
  ReplanSummary& s = out.summary;
  s.cycles = static_cast<int>(out.cycles.size());
  std::vector<int> order(out.cycles.size());
  std::iota(order.begin(), order.end(), 0);
  for (const ReplanCycle& k : out.cycles) {
    const bool same = k.replanned.v == k.recorded.v && k.replanned.vy == k.recorded.vy &&
                      k.replanned.omega == k.recorded.omega;
    s.identical += same;
    s.outcome_changes += k.replanned_outcome != k.recorded_outcome;
    s.bad_input += k.replanned_outcome == core::Outcome::kBadInput;
    s.max_dv = std::max(s.max_dv, k.dv());
    s.max_domega = std::max(s.max_domega, k.domega());
    s.mean_dv += k.dv();
    s.mean_domega += k.domega();
  }
  if (s.cycles > 0) {
    s.mean_dv /= s.cycles;
    s.mean_domega /= s.cycles;
  }
  // How much a command changed: speed and turn in one figure (1 rad/s counts as 0.5 m/s).
  const auto change = [&](int i) {
    const ReplanCycle& k = out.cycles[static_cast<size_t>(i)];
    return k.dv() + 0.5 * k.domega();
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return change(a) > change(b); });
  for (int i : order) {
    if (s.changed_most.size() >= 10 || change(i) == 0.0) break;
    s.changed_most.push_back(i);
  }
  return out;
}

}  // namespace colav::sim
