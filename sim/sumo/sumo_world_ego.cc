#include "sim/sumo/sumo_world_impl.h"

namespace gtrs::sim::internal {

void SumoWorld::Step() {
  RequireRunning();
  Guard("Step", [&] {
    if (pending_) {
      sumo::Vehicle::moveToXY(ego_id_, "", -1, pending_->x, pending_->y, pending_->angle_deg,
                              kKeepRouteExact, kMatchThresholdM);
      sumo::Vehicle::setSpeed(ego_id_, pending_->speed_mps);
      commanded_speed_mps_ = pending_->speed_mps;
      pending_.reset();
    }
    sumo::Simulation::step();
    pose_override_.reset();
  });
  if (!replay_.empty() && replay_.back().kind == 'S') {
    ++replay_.back().steps;
  } else {
    replay_.push_back({'S', 1});
  }
}

void SumoWorld::SetEgoExternal(const core::Pose2& rear_axle, double speed_mps) {
  if (!std::isfinite(rear_axle.x) || !std::isfinite(rear_axle.y) ||
      !std::isfinite(rear_axle.heading) || !std::isfinite(speed_mps)) {
    throw core::ProgrammerError("SetEgoExternal: pose and speed must be finite");
  }
  RequireRunning();
  Guard("SetEgoExternal", [&] {
    if (!EgoPresent())
      throw SimulatorError("SetEgoExternal: the ego '" + ego_id_ +
                           "' is not in the simulation at t=" + Text(sumo::Simulation::getTime()) +
                           " s");
    if (!external_) {
      sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeExternal);
      sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeExternal);
      external_ = true;
    }
    const double heading = rear_axle.heading;
    const Vec2 front{rear_axle.x + ego_front_length_m_ * std::cos(heading),
                     rear_axle.y + ego_front_length_m_ * std::sin(heading)};
    // SUMO cannot reverse: a (slightly) negative speed becomes a stop.
    pending_ = EgoCommand{front.x, front.y, YawToNaviDegrees(heading), std::max(0.0, speed_mps)};
  });
  replay_.push_back({'X', 0, rear_axle.x, rear_axle.y, rear_axle.heading, speed_mps});
}

void SumoWorld::SetEgoExpert() {
  RequireRunning();
  replay_.push_back({'E'});
  Guard("SetEgoExpert", [&] {
    pending_.reset();
    if (!external_) return;
    external_ = false;
    if (!EgoPresent()) return;  // gone (arrived): nothing to hand back
    sumo::Vehicle::setSpeed(ego_id_, -1.0);
    sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeDefault);
    sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeDefault);
  });
}

void SumoWorld::RestoreEgoControl() {
  external_ = false;
  pending_.reset();
  pose_override_.reset();
  commanded_speed_mps_ = 0.0;
  if (!EgoPresent()) return;
  // SUMO 1.15 saves the type of a vehicle added through libsumo but not
  // the vehicle's reference to it: such an ego comes back as
  // DEFAULT_VEHTYPE. Put it back on its own type before anything moves.
  const std::string type = sumo::Vehicle::getParameter(ego_id_, kParamType);
  if (!type.empty() && type != sumo::Vehicle::getTypeID(ego_id_))
    sumo::Vehicle::setType(ego_id_, type);
  ego_front_length_m_ = EgoFrontLength(sumo::Vehicle::getLength(ego_id_));
  const std::vector<double> speed = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamSpeed));
  if (speed.size() == 1) commanded_speed_mps_ = speed[0];
  if (sumo::Vehicle::getParameter(ego_id_, kParamControl) == "external") {
    // SUMO's state keeps neither speed nor lane change modes nor setSpeed.
    sumo::Vehicle::setSpeedMode(ego_id_, kSpeedModeExternal);
    sumo::Vehicle::setLaneChangeMode(ego_id_, kLaneChangeModeExternal);
    sumo::Vehicle::setSpeed(ego_id_, commanded_speed_mps_);
    external_ = true;
    const std::vector<double> p = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamPending));
    if (p.size() == 4) pending_ = EgoCommand{p[0], p[1], p[2], p[3]};
  }
  const std::vector<double> pose = ParseNumbers(sumo::Vehicle::getParameter(ego_id_, kParamPose));
  if (pose.size() == 3) pose_override_ = SumoPose{pose[0], pose[1], pose[2]};
}

}  // namespace gtrs::sim::internal
