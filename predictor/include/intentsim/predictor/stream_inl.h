#pragma once
// Template definitions for stream.h.

namespace intentsim::predictor {

template <typename LocationFn>
std::vector<PickSegment> FindPickSegments(const std::vector<Segment>& segments,
                                          const GoalSet& goals, LocationFn location_at_grasp) {
  std::vector<PickSegment> picks;
  // The first frame of the current run of null segments, while inside one.
  bool in_approach = false;
  int approach_start = 0;
  for (const Segment& s : segments) {
    if (s.is_null()) {
      if (!in_approach) approach_start = s.start;
      in_approach = true;
      continue;
    }
    std::optional<int> goal = goals.Find(s.label);
    if (in_approach && goal && s.start > approach_start) {
      PickSegment p;
      p.start = approach_start;
      p.grasp = s.start;
      p.goal = *goal;
      p.location = location_at_grasp(*goal, s.start);
      picks.push_back(p);
    }
    in_approach = false;
  }
  return picks;
}

}  // namespace intentsim::predictor
