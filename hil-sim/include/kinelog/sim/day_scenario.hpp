// A long mixed recording (`kinelog-sim day`, docs/simulated-subject.md "A day"): quiet
// standing, sitting down, sitting, standing up, walking bouts at changing speeds, turns and
// pauses, planned from a seed and stitched with smooth transitions. Walking is the walking
// model of gait_model.hpp (one WalkingModel per bout, its amplitude ramped up at the bout's
// start and down at its end), so there is one walking model in the simulator; between
// bouts the foot stays on the ground and the segments rotate about the ankle and the knee.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "kinelog/host/gait.hpp"
#include "kinelog/sim/gait_model.hpp"

namespace kinelog::sim {

enum class Activity { stand, sit_down, sit, stand_up, walk, turn };

/// The activity's name in the segments CSV: stand, sit-down, sit, stand-up, walk, turn.
std::string_view activity_name(Activity a);

/// One piece of the day. Walking (walk, turn) lasts `strides` strides at `speed_kmh` from
/// `start_s`: the amplitude grows over the bout's first ramp and shrinks to nothing over
/// its last, so the bout begins and ends standing still and upright.
struct DaySegment {
    Activity activity = Activity::stand;
    double start_s = 0.0;
    double end_s = 0.0;
    double speed_kmh = 0.0;  // walk, turn
    int strides = 0;         // walk, turn
    bool walking() const { return activity == Activity::walk || activity == Activity::turn; }
};

/// What the day is made of; every duration is drawn uniformly between its min and max.
struct DayPlan {
    std::uint64_t seed = 1;
    double duration_s = 3600.0;
    double first_stand_s = 10.0;  // standing at the start (the static period)
    double ramp_s = 2.0;          // into and out of each walking bout
    std::vector<double> speeds_kmh{kPaperSpeedsKmh.begin(), kPaperSpeedsKmh.end()};
    double bout_min_s = 10.0, bout_max_s = 120.0;  // a walking bout
    double pause_min_s = 1.0, pause_max_s = 4.0;   // standing between bouts and turns
    double rest_min_s = 5.0, rest_max_s = 60.0;    // standing for a while
    double sit_min_s = 20.0, sit_max_s = 180.0;    // sitting
    double sit_transition_s = 2.5;                 // sitting down, standing up
    int turn_strides = 3;                          // a turn: a few slower strides
    double turn_speed_factor = 0.6;                // of the bout before it
};

/// The segments of a day, contiguous from 0 to plan.duration_s, in time order; starts with
/// plan.first_stand_s of standing and ends standing or sitting. Deterministic from the
/// plan (its seed). Throws host::InputError for an impossible plan.
std::vector<DaySegment> plan_day(const DayPlan& plan, const SpeedScaling& scaling = {});

/// The segments CSV: start_s,end_s,activity,speed_km_h,strides.
std::string day_segments_csv(const std::vector<DaySegment>& segments);

/// The body through a day of segments.
class DayModel {
  public:
    DayModel(const WinterCurves& curves, std::vector<DaySegment> segments, double ramp_s,
             const BodyGeometry& body = {}, const SpeedScaling& scaling = {});

    BodyState at(double t) const;
    /// The segment at t (the last one beyond the end).
    const DaySegment& segment_at(double t) const;
    const std::vector<DaySegment>& segments() const { return segments_; }
    /// Every walking bout's ICs and FCs (WalkingModel::events), in time order.
    std::vector<host::GaitEventTime> events() const;

    /// The last heel strike of the instrumented leg at or before t within a walking
    /// segment, and how much of the steady motion the bout had then (0-1, linear over the
    /// ramps), for the heel-strike vibration.
    struct Strike {
        double time_s = 0.0;
        double weight = 0.0;
        double speed_kmh = 0.0;
    };
    bool last_strike(double t, Strike& out) const;

  private:
    std::size_t index_at(double t) const;

    std::vector<DaySegment> segments_;
    std::vector<WalkingModel> walks_;  // one per walking segment
    std::vector<int> walk_index_;      // per segment: its walk, or -1
    std::vector<double> starts_;
    double ramp_s_;
    BodyGeometry body_;
};

}  // namespace kinelog::sim
