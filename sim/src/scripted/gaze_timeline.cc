#include "scripted/gaze_timeline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "angles.h"

namespace intentsim::sim::scripted {
namespace {

class TimelineBuilder {
 public:
  TimelineBuilder(const SceneModel& scene, const GazeParams& g, std::mt19937_64* rng)
      : scene_(scene), g_(g), rng_(*rng) {}

  // `frames`: the body script (where the person stands and faces, for scripted glances).
  std::vector<Fixation> Build(const std::vector<ActionEvents>& events, int num_frames,
                              const std::vector<ScriptFrame>& frames) {
    out_.clear();
    for (size_t k = 0; k < events.size(); ++k) {
      const ActionEvents& e = events[k];
      const ActionChoices& c = e.choices;
      const double t_idle = e.idle_start * kDt;
      // Scripted leads and actions without a look at the object keep the eyes off the object
      // until t_obj: no switch to it near arrival, the walk destination beside it.
      const bool avoid = c.gaze_lead_sec.has_value() || !c.look_at_object;
      const double t_lead = c.gaze_lead_sec ? *c.gaze_lead_sec : Lead();
      const double t_prev_end = k > 0 ? events[k - 1].release * kDt + g_.release_hold_sec : 0.0;
      if (c.gaze_lead_sec && e.reach_onset * kDt - t_lead < t_prev_end) {
        throw std::invalid_argument(
            "EpisodeSpec::script[" + std::to_string(c.index) +
            "].gaze_lead_sec = " + std::to_string(t_lead) + " s does not fit: only " +
            std::to_string(e.reach_onset * kDt - t_prev_end) +
            " s between the previous action's release and the reach onset; hint: a shorter "
            "lead or a longer idle_sec");
      }
      const double t_obj = !c.look_at_object ? e.contact * kDt
                           : c.gaze_lead_sec ? e.reach_onset * kDt - t_lead
                                             : std::max(t_idle, e.reach_onset * kDt - t_lead);
      // Idle and the walk to the object.
      const double t_walk = e.walk_pick_start * kDt;
      Idle(std::min(t_idle, t_obj), std::min(t_walk, t_obj), e.goal, !avoid);
      if (k > 0 && !avoid && Uniform() < g_.previous_spot_probability) {
        // One re-fixation of the previous placement while turning away from it.
        GazeTarget prev;
        prev.point = events[k - 1].place_spot + Jitter(g_.approach_jitter_m);
        const double t_prev = std::min(t_walk, t_obj);
        if (t_prev > t_prev_end) {
          Push(std::max(t_prev_end, t_prev - Fix()), prev);
        }
      }
      const double t_switch = avoid ? 1e18 : e.walk_pick_end * kDt - g_.destination_switch_sec;
      std::vector<int> near;
      for (const auto& [goal, dist] : e.neighbours) {
        if (dist <= g_.neighbour_radius_m) near.push_back(goal);
      }
      if (avoid) near.clear();
      Walk(std::min(t_walk, t_obj), t_obj, avoid ? e.look_away : e.pick_destination, e.goal,
           t_switch, near, e.walk_pick_end * kDt - g_.path_fixation_end_sec);
      // The object, from t_obj until shortly after lift-off (no saccade away during the reach).
      // The gaze leaves the object shortly after grasp completion (contact) or after lift-off.
      // Or, on a share of the grasps, before contact: then the last fixation of the object
      // still lasts at least fixation_min_sec.
      const int exit_ref =
          !avoid && Uniform() < g_.exit_at_contact_probability ? e.contact : e.lift;
      double t_exit =
          exit_ref * kDt + SampleLogNormal(rng_, g_.exit_delay_median_sec, g_.exit_delay_sigma_log,
                                           g_.exit_delay_min_sec, g_.exit_delay_max_sec);
      if (!avoid && Uniform() < g_.early_exit_probability) {
        const double early =
            g_.early_exit_min_sec + (g_.early_exit_max_sec - g_.early_exit_min_sec) * Uniform();
        t_exit = std::max(t_obj + g_.fixation_min_sec, e.contact * kDt - early);
      }
      GazeTarget obj;
      obj.kind = GazeTarget::Kind::kGoal;
      obj.goal = e.goal;
      if (c.look_at_object) {
        const size_t first = out_.size();
        Dwell(t_obj, t_exit, obj, g_.object_jitter_m);
        if (c.gaze_lead_sec && first < out_.size()) {
          out_[first].arrive = true;
          out_[first].target.offset.setZero();
        }
      }
      // Scripted distractors: evenly spread over the approach before t_obj, each up to
      // scripted_glance_max_sec.
      if (!c.distractors.empty()) {
        const double w0 = std::min(t_walk, t_obj), w1 = t_obj - g_.scripted_glance_end_sec;
        const double slot = (w1 - w0) / static_cast<double>(c.distractors.size());
        if (slot < g_.scripted_glance_min_slot_sec) {
          throw std::invalid_argument("EpisodeSpec::script[" + std::to_string(c.index) +
                                      "].distractors: " + std::to_string(c.distractors.size()) +
                                      " glances do not fit in the " +
                                      std::to_string(std::max(0.0, w1 - w0)) +
                                      " s approach; hint: fewer distractors");
        }
        for (size_t d = 0; d < c.distractors.size(); ++d) {
          GazeTarget target;
          const int body = c.distractors[d];
          const auto it = std::find(scene_.goal_bodies().begin(), scene_.goal_bodies().end(), body);
          if (it != scene_.goal_bodies().end()) {
            target.kind = GazeTarget::Kind::kGoal;
            target.goal = static_cast<int>(it - scene_.goal_bodies().begin());
          } else {
            target.point = scene_.body(body).X_WB.translation();
          }
          // Within its slot, the glance goes where the target is most in front of the body
          // (the eyes and head cannot look behind).
          const double dur =
              std::min(g_.scripted_glance_max_sec, g_.scripted_glance_slot_share * slot);
          const Eigen::Vector3d p_target = scene_.body(body).X_WB.translation();
          double best_t = w0 + static_cast<double>(d) * slot, best_angle = 1e9;
          for (double t = w0 + static_cast<double>(d) * slot;
               t <= w0 + static_cast<double>(d + 1) * slot - dur + 1e-9;
               t += g_.scripted_glance_step_sec) {
            double worst = 0.0;
            for (double u = t; u <= t + dur; u += g_.scripted_glance_check_sec) {
              const int f =
                  std::clamp(static_cast<int>(u * kFps), 0, static_cast<int>(frames.size()) - 1);
              const Eigen::Vector2d to = p_target.head<2>() - frames[f].cmd.p_W_base;
              const Eigen::Vector2d fwd = Forward(frames[f].cmd.yaw);
              worst = std::max(
                  worst, std::abs(std::atan2(fwd.x() * to.y() - fwd.y() * to.x(), fwd.dot(to))));
            }
            if (worst < best_angle - 1e-9) {
              best_angle = worst;
              best_t = t;
            }
          }
          forced_.push_back({best_t, dur, target, true});
        }
      }
      // To the placement: destination/path while walking, the spot from t_spot to release.
      double t_spot = e.place_onset * kDt - Lead();
      t_spot = std::min(t_spot, e.release * kDt - g_.place_lead_min_sec);
      t_spot = std::max(t_spot, t_exit);
      Walk(t_exit, t_spot, e.place_destination, e.goal, 1e18, {},
           e.walk_place_end * kDt - g_.path_fixation_end_sec);
      GazeTarget spot;
      spot.point = e.place_spot;
      const double t_end = e.release * kDt + g_.release_hold_sec;
      Dwell(t_spot, t_end, spot, g_.spot_jitter_m);
      // Look-ahead to the next object during this action's idle or walks (Mennie et al. 2007).
      if (k + 1 < events.size() && Uniform() < g_.look_ahead_probability) {
        const ActionChoices& next = events[k + 1].choices;
        GazeTarget target;
        target.kind = GazeTarget::Kind::kGoal;
        target.goal = events[k + 1].goal;
        const double t = events[k + 1].reach_onset * kDt - g_.look_ahead_min_sec -
                         (g_.look_ahead_max_sec - g_.look_ahead_min_sec) * Uniform();
        const double dur =
            g_.look_ahead_duration_min_sec +
            (g_.look_ahead_duration_max_sec - g_.look_ahead_duration_min_sec) * Uniform();
        if (!next.gaze_lead_sec && next.look_at_object)
          look_aheads_.push_back({t, dur, target, false});
      }
      busy_.push_back({t_obj, e.contact * kDt + g_.busy_after_contact_sec});
      busy_.push_back({t_spot, t_end});
    }
    if (!events.empty()) {
      Idle(events.back().release * kDt + g_.release_hold_sec, num_frames * kDt + 1.0, -1, false);
    }
    for (const Glance& la : look_aheads_) InsertGlance(la, true);
    for (const Glance& la : forced_) InsertGlance(la, false);
    return out_;
  }

 private:
  struct Glance {
    double t, duration;
    GazeTarget target;
    bool arrive;  // scripted: the eyes land on the target at t (Fixation::arrive)
  };

  double Uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  double Fix() {
    return SampleLogNormal(rng_, g_.fixation_median_sec, g_.fixation_sigma_log, g_.fixation_min_sec,
                           g_.fixation_max_sec);
  }
  double Lead() {
    const double u = Uniform();
    if (u < g_.short_lead_probability) {
      return g_.short_lead_min_sec + (g_.short_lead_max_sec - g_.short_lead_min_sec) * Uniform();
    }
    if (u < g_.short_lead_probability + g_.late_lead_probability) {
      return g_.late_lead_min_sec + (g_.late_lead_max_sec - g_.late_lead_min_sec) * Uniform();
    }
    return SampleLogNormal(rng_, g_.lead_median_sec, g_.lead_sigma_log, g_.lead_min_sec,
                           g_.lead_max_sec);
  }
  Eigen::Vector3d Jitter(double sd) {
    std::normal_distribution<double> n(0.0, sd);
    return Eigen::Vector3d(n(rng_), n(rng_), n(rng_));
  }
  void Push(double t, const GazeTarget& target) {
    if (!out_.empty() && t < out_.back().t) t = out_.back().t;
    out_.push_back({t, target, false});
  }
  GazeTarget Distractor(int current_goal) {
    GazeTarget t;
    const int n = scene_.num_goals();
    if (n > 1 && Uniform() < g_.distractor_object_share) {
      int g = std::uniform_int_distribution<int>(0, n - 2)(rng_);
      if (current_goal >= 0 && g >= current_goal) ++g;
      t.kind = GazeTarget::Kind::kGoal;
      t.goal = g;
      t.offset = Jitter(g_.object_jitter_m);
    } else {
      const auto& locs = scene_.location_bodies();
      const int b = locs[std::uniform_int_distribution<size_t>(0, locs.size() - 1)(rng_)];
      t.point = scene_.body(b).X_WB.translation() + Jitter(g_.furniture_jitter_m);
    }
    return t;
  }
  // Re-fixations on one target.
  void Dwell(double t0, double t1, GazeTarget target, double jitter_m) {
    for (double t = t0; t < t1; t += std::max(Fix(), g_.refixation_min_sec)) {
      target.offset = Jitter(jitter_m);
      Push(t, target);
    }
  }
  // Idle: the scene, distractor objects, the previous spot; with `locate`, the next object too
  // (locating fixations).
  void Idle(double t0, double t1, int next_goal, bool locate) {
    for (double t = t0; t < t1;) {
      const double d = Fix() * g_.idle_fixation_factor;
      if (locate && next_goal >= 0 && g_.idle_next_object_share > 0.0 &&
          Uniform() < g_.idle_next_object_share) {
        // A locating fixation of the object the person will take next.
        GazeTarget next;
        next.kind = GazeTarget::Kind::kGoal;
        next.goal = next_goal;
        next.offset = Jitter(g_.object_jitter_m);
        Push(t, next);
      } else {
        Push(t, Distractor(next_goal));
      }
      t += d;
    }
  }
  // Walking: the destination, the path ahead (travel fixations) and distractor glances; after
  // t_switch the object itself.
  // `near`: neighbours of the object, fixated instead of the destination (neighbour_share) and
  // instead of the object after t_switch (1 - switch_object_share).
  // No path fixation lasts beyond `t_path_end` (into the last steps, when the floor ahead is
  // under the furniture).
  void Walk(double t0, double t1, const Eigen::Vector3d& destination, int goal, double t_switch,
            const std::vector<int>& near, double t_path_end) {
    for (double t = t0; t < t1;) {
      const double d = Fix() * g_.walk_fixation_factor;
      GazeTarget target;
      const double u = Uniform();
      auto neighbour = [&] {
        target.kind = GazeTarget::Kind::kGoal;
        target.goal = near[std::uniform_int_distribution<size_t>(0, near.size() - 1)(rng_)];
        target.offset = Jitter(g_.approach_jitter_m);
      };
      // A path fixation that would last into the last steps goes to the destination, the object
      // or a neighbour instead (not to a distractor).
      const bool path = u < g_.path_fixation_share;
      if (path && t + d <= t_path_end) {
        target.kind = GazeTarget::Kind::kPath;
      } else if (!path && u < g_.path_fixation_share + g_.distractor_rate_hz * d) {
        target = Distractor(goal);
      } else if (t >= t_switch && goal >= 0) {
        if (near.empty() || Uniform() < g_.switch_object_share) {
          target.kind = GazeTarget::Kind::kGoal;
          target.goal = goal;
          target.offset = Jitter(g_.approach_jitter_m);
        } else {
          neighbour();
        }
      } else if (!near.empty() && Uniform() < g_.neighbour_share) {
        neighbour();
      } else {
        target.point = destination + Jitter(g_.destination_jitter_m);
      }
      Push(t, target);
      t += d;
    }
  }
  // Inserts a glance; `respect_busy`: not while the hand is in flight (look-aheads).
  void InsertGlance(const Glance& la, bool respect_busy) {
    const double t0 = la.t, t1 = la.t + la.duration;
    for (const auto& [b0, b1] : busy_) {
      if (respect_busy && t1 > b0 && t0 < b1) return;
    }
    if (t0 <= 0.0) return;
    // The fixation active at t1 resumes after the glance.
    auto active = [&](double t) {
      size_t i = 0;
      while (i + 1 < out_.size() && out_[i + 1].t <= t) ++i;
      return i;
    };
    if (out_.empty()) return;
    const Fixation resume{t1, out_[active(t1)].target, false};
    out_.erase(std::remove_if(out_.begin(), out_.end(),
                              [&](const Fixation& f) { return f.t >= t0 && f.t <= t1; }),
               out_.end());
    const GazeTarget& g = la.target;
    const size_t at = std::upper_bound(out_.begin(), out_.end(), t0,
                                       [](double t, const Fixation& f) { return t < f.t; }) -
                      out_.begin();
    out_.insert(out_.begin() + at, {Fixation{t0, g, la.arrive}, resume});
  }

  const SceneModel& scene_;
  const GazeParams& g_;
  std::mt19937_64& rng_;
  std::vector<Fixation> out_;
  std::vector<Glance> look_aheads_;
  std::vector<Glance> forced_;  // scripted distractor glances
  std::vector<std::pair<double, double>> busy_;
};

}  // namespace

std::vector<Fixation> BuildGazeTimeline(const SceneModel& scene, const GazeParams& params,
                                        const BodyScript& script, std::mt19937_64* rng) {
  TimelineBuilder builder(scene, params, rng);
  return builder.Build(script.events, static_cast<int>(script.frames.size()), script.frames);
}

}  // namespace intentsim::sim::scripted
