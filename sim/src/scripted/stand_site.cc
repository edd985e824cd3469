#include "scripted/stand_site.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "angles.h"
#include "scripted/grasp_geometry.h"
#include "scripted/variants.h"

namespace intentsim::sim::scripted {
StandSiteSearch::StandSiteSearch(const SceneModel& scene, const ParticipantParams& participant,
                                 const FloorGrid& grid, PlanningWorld* planning)
    : scene_(scene),
      p_(participant),
      m_(participant.motion),
      site_(participant.motion.site),
      grid_(grid),
      planning_(planning) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int b : scene.location_bodies()) c += scene.body(b).X_WB.translation().head<2>();
  room_centre_ = scene.location_bodies().empty()
                     ? c
                     : Eigen::Vector2d(c / static_cast<double>(scene.location_bodies().size()));
}

bool StandSiteSearch::CanPlace(int body, int placement) {
  const Eigen::Vector3d floor = FootprintCentre(scene_, placement);
  if (floor.z() <= site_.high_board_z_m) return true;
  const ObjectGeometry geo = GeometryOf(scene_, body, m_.grasp);
  const auto key = std::make_tuple(geo.radius, geo.height, geo.top_grasp, placement);
  if (const auto it = can_place_.find(key); it != can_place_.end()) return it->second;
  const double tilt = m_.side_grasp_tilt_deg * kDegToRad;
  const Site site = FindAt(
      placement,
      [&](const Eigen::Vector2d& a) { return NaturalHand(m_.grasp, geo, floor, a, true, tilt); },
      ChooseSide(placement), 1.0);
  return can_place_[key] = site.reachable && site.depth <= site_.clean_depth_m;
}

FurnitureSide StandSiteSearch::ChooseSide(int placement,
                                          std::optional<Eigen::Vector2d> toward) const {
  const ScenePlacement& pl = scene_.placements()[placement];
  const SceneBody& f = scene_.body(pl.body);
  // The support shape under the placement.
  Eigen::Vector3d half(0.3, 0.3, 0.01);
  Eigen::Vector3d p_S = pl.p_BP;
  double best = 1e9;
  for (const SceneShape& s : f.shapes) {
    if (!s.support) continue;
    const Eigen::Vector3d q = s.X_BS.inverse() * pl.p_BP;
    const double dz = std::abs(q.z() - 0.5 * s.size.z());
    if (dz < best) {
      best = dz;
      half = 0.5 * s.size;
      p_S = q;
    }
  }
  const Eigen::Matrix3d R_WB = f.X_WB.linear();
  const Eigen::Vector2d to_room = room_centre_ - f.X_WB.translation().head<2>();
  struct Side {
    Eigen::Vector2d n;
    double edge, score;
  };
  std::vector<Side> sides;
  const bool table = f.surface == SurfaceKind::kTable;
  for (int axis = 0; axis < 2; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
      n_B[axis] = sign;
      Eigen::Vector2d n = (R_WB * n_B).head<2>();
      if (n.norm() < 1e-6) continue;
      n.normalize();
      const double edge = half[axis] - sign * p_S[axis];
      double score;
      if (table) {
        // The edge nearest the placement; ties (the centre) go to the room side. Sides where
        // another body (a chair) leaves no room to stand and step back are avoided.
        score = -edge + site_.room_side_weight_m * n.dot(to_room.normalized());
        if (toward) {
          const Eigen::Vector2d to_person = *toward - f.X_WB.translation().head<2>();
          if (to_person.norm() > 1e-6)
            score += site_.toward_side_weight_m * n.dot(to_person.normalized());
        }
        const Eigen::Vector2d stand = pl.p_WP.head<2>() + n * (std::max(0.0, edge) + m_.stand_off);
        for (double d = 0.0; d <= site_.step_back_m + 1e-9; d += site_.side_check_step_m) {
          const int other = grid_.HardBodyAt(stand + n * d);
          if (other >= 0 && other != pl.body) score -= site_.blocked_side_penalty_m;
        }
      } else {
        // Shelves open along their local y toward the room.
        score = axis == 1 ? n.dot(to_room) : -1e9;
      }
      sides.push_back({n, edge, score});
    }
  }
  const Side& s = *std::max_element(sides.begin(), sides.end(),
                                    [](const Side& a, const Side& b) { return a.score < b.score; });
  return {s.n, std::max(0.0, s.edge)};
}

Site StandSiteSearch::Find(int placement, const HandPoseFn& hand_of,
                           const Eigen::Vector2d& p_W_person, std::mt19937_64* rng) {
  if (scene_.body(scene_.placements()[placement].body).surface == SurfaceKind::kTable) {
    const double drawn_lateral = DrawLateral(rng);
    const FurnitureSide toward_side = ChooseSide(placement, p_W_person);
    const FurnitureSide nearest_side = ChooseSide(placement);
    Site toward = FindAt(placement, hand_of, toward_side, drawn_lateral);
    if ((toward.reachable && toward.depth < site_.clear_depth_m) ||
        toward_side.outward.isApprox(nearest_side.outward)) {
      return toward;
    }
    Site nearest = FindAt(placement, hand_of, nearest_side, drawn_lateral);
    // The better of the two: reachable first, then the shallower.
    if (toward.reachable && (!nearest.reachable || toward.depth < nearest.depth)) return toward;
    return nearest;
  }
  return FindAt(placement, hand_of, ChooseSide(placement), DrawLateral(rng));
}

double StandSiteSearch::DrawLateral(std::mt19937_64* rng) const {
  return m_.stand_lateral_sd_m > 0.0
             ? std::clamp(std::normal_distribution<double>(kShoulderOffset * p_.height_scale,
                                                           m_.stand_lateral_sd_m)(*rng),
                          site_.lateral_min_m, site_.lateral_max_m) /
                   (kShoulderOffset * p_.height_scale)
             : 1.0;
}

Site StandSiteSearch::FindAt(int placement, const HandPoseFn& hand_of, const FurnitureSide& side,
                             double drawn) {
  const Eigen::Vector2d n = side.outward;
  const double edge = side.edge;
  const Eigen::Vector3d p_WP = scene_.placements()[placement].p_WP;
  const Eigen::Vector2d facing = -n;
  Site best;
  double best_depth = std::numeric_limits<double>::infinity();
  // The preferred stand point: the right shoulder in line with the object, shifted by a
  // random lateral offset (`drawn`, stand_lateral_sd_m); then the fixed candidates.
  for (const double lateral_share : {drawn, 1.0, 0.5, 0.0, 1.5})
    for (const double grasp_yaw : {0.0, 0.7, -0.7, 1.4, -1.4}) {
      const double lateral = kShoulderOffset * lateral_share * p_.height_scale;
      const Eigen::Vector2d a = Eigen::Rotation2Dd(grasp_yaw) * facing;
      Site site;
      site.outward = n;
      site.yaw = YawFacing(facing);
      // Low targets under a shelf board (MoGaze's lowest laiva level) need a squat: the last
      // candidates crouch deep instead of bending the trunk into the board above (the very
      // last one deeper still: a short person reaching deep into the second board).
      // A squat no deeper than the one before (the lowest boards) is not tried again.
      for (const double crouch_share : {1.0, 0.5, 0.0, -1.0, -2.0}) {
        site.X_WHand = hand_of(a);
        const double h = site.X_WHand.translation().z();
        const double crouch =
            crouch_share >= 0.0
                ? crouch_share * std::clamp((site_.crouch_top_m - h) * site_.crouch_gain, 0.0,
                                            site_.max_crouch_m)
                : site_.squat_gain *
                      std::clamp(site_.squat_top_m - site_.squat_step_m * (crouch_share + 1.0) - h,
                                 0.0, site_.max_squat_m);
        if (crouch_share < -1.0 && crouch <= site.crouch) continue;
        site.crouch = crouch;
        for (int closer = crouch_share < 0.0 ? -4 : -2, found = 0; closer < 6 && !found; ++closer) {
          const double dist = edge + m_.stand_off - site_.closer_step_m * closer;
          site.base = p_WP.head<2>() + n * dist + LeftOf(facing) * lateral;
          for (double lean_deg = 0.0; lean_deg <= site_.max_lean_deg && !found;
               lean_deg += site_.lean_step_deg) {
            BodyCommand c;
            c.p_W_base = site.base;
            c.yaw = site.yaw;
            c.lean = lean_deg * kDegToRad;
            c.crouch = site.crouch;
            c.right_hand.R_WHand = site.X_WHand.linear();
            c.right_hand.p_WHand = site.X_WHand.translation();
            c.right_hand.elbow_hint_W = BaseFrame(site.base, site.yaw).linear() * kElbowHint_B;
            Eigen::Vector3d p_WRHand;
            const ArmIkSolution ik = planning_->Reach(c, &p_WRHand);
            const double err = (p_WRHand - site.X_WHand.translation()).norm();
            if (ik.reachable && err < site_.reach_tolerance_m) {
              // A little slack so the arm is not fully stretched.
              site.lean = std::min(site_.max_lean_deg,
                                   lean_deg + (lean_deg > 0.0 ? site_.lean_slack_deg : 0.0)) *
                          kDegToRad;
              c.lean = site.lean;
              site.reachable = planning_->Reach(c, &p_WRHand).reachable;
              if (!site.reachable) {
                site.lean = lean_deg * kDegToRad;
                c.lean = site.lean;
                site.reachable = true;
              }
              found = 1;
              // The grasp posture and the hand drawn back along the approach (pre-grasp and lift
              // points) must stay clear of the furniture.
              // The elbow posture may change (kElbowVariants_B) when the preferred one
              // touches the furniture.
              const Eigen::Vector3d f3(facing.x(), facing.y(), 0.0);
              for (int elbow = 0; elbow < kNumElbowVariants; ++elbow) {
                c.right_hand.elbow_hint_W =
                    BaseFrame(site.base, site.yaw).linear() * kElbowVariants_B[elbow];
                // A depth of best_depth or more only says "not better".
                double depth = planning_->Penetration(c, best_depth);
                for (const Eigen::Vector3d& d :
                     {Eigen::Vector3d(-f3 * m_.pre_grasp_distance +
                                      Eigen::Vector3d(0, 0, site_.pre_grasp_lift_m)),
                      Eigen::Vector3d(-f3 * kDrawBack +
                                      Eigen::Vector3d(0, 0, site_.draw_back_lift_m))}) {
                  // No better than the best candidate already: the other postures cannot
                  // make it one (the depth is their maximum).
                  if (depth >= best_depth) break;
                  BodyCommand back = c;
                  back.right_hand.p_WHand += d;
                  depth = std::max(depth, planning_->Penetration(back, best_depth));
                }
                if (depth < best_depth) {
                  best_depth = depth;
                  best = site;
                  best.elbow = elbow;
                  best.depth = depth;
                }
                if (depth < site_.clear_depth_m) break;
              }
            }
          }
        }
        if (best_depth < site_.clear_depth_m) return best;
      }
    }
  if (std::isfinite(best_depth)) return best;
  best.outward = n;
  best.yaw = YawFacing(facing);
  best.base = p_WP.head<2>() + n * (edge + m_.stand_off) + LeftOf(facing) * kShoulderOffset;
  best.X_WHand = hand_of(facing);
  best.lean = site_.unreachable_lean_deg * kDegToRad;
  best.reachable = false;
  best.depth = std::numeric_limits<double>::infinity();
  return best;
}

double StandSiteSearch::StepBack(const Eigen::Vector2d& stand, const Eigen::Vector2d& outward,
                                 int body) const {
  double ok = 0.0;
  for (double d = site_.step_back_step_m; d <= site_.step_back_m + 1e-9;
       d += site_.step_back_step_m) {
    const int other = grid_.HardBodyAt(stand + outward * d);
    if (other >= 0 && other != body) break;
    ok = d;
  }
  return ok;
}

}  // namespace intentsim::sim::scripted
