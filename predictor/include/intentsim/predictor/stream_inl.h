#pragma once
// Template definitions for stream.h.

namespace intentsim::predictor {

template <typename LocationFn>
std::vector<PickSegment> FindPickSegments(const std::vector<Segment>& segments,
                                          const GoalSet& goals, LocationFn location_at_grasp) {
  std::vector<PickSegment> picks;
  // approach_start: the first frame of the current run of null segments, if inside one.
  std::optional<int> approach_start;
  for (const Segment& s : segments) {
    if (s.is_null()) {
      if (!approach_start) approach_start = s.start;
      continue;
    }
    std::optional<int> goal = goals.Find(s.label);
    if (approach_start && goal && s.start > *approach_start) {
      PickSegment p;
      p.start = *approach_start;
      p.grasp = s.start;
      p.goal = *goal;
      p.location = location_at_grasp(*goal, s.start);
      picks.push_back(p);
    }
    approach_start.reset();
  }
  return picks;
}

}  // namespace intentsim::predictor
