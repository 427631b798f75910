// How the charging turns fixes into charges: when a trip ends, which gaps are bridged along the
// network, what evidence counts as good, and what the operator does with degraded or bridged metres.
#pragma once

#include <string>

#include "tolling/matching/route_decoder.hpp"

namespace urbantoll::charging {

/// How a trip's path is made (docs/tolling.md, "The charged path"):
///  - decoded: the route the HMM decodes from the trip's fixes (matching::RouteDecoder), settled
///    once the Viterbi paths agree; the path's evidence is the route's certainty;
///  - fix_steps: each matched fix joined to the previous one along the network (the map-aided
///    positioning's own segment labels), kept as the baseline it is compared with.
enum class PathMethod { Decoded, FixSteps };
const char* to_string(PathMethod m);
/// Inverse of to_string ("decoded", "fix_steps"); false for an unknown name.
bool parse_path_method(const std::string& name, PathMethod& out);

/// What is billed of metres whose evidence is not good (docs/tolling.md, "Evidence classes and policies"):
///  - charge: billed as measured (status charged);
///  - lower_bound: each record billed at its distance minus the position uncertainty at both of
///    its ends (status lower_bound; never below 0): the length the vehicle drove at least;
///  - hold: the amount is computed but not billed (status held), for review; held amounts do not
///    count toward the daily cap.
enum class EvidencePolicy { Charge, LowerBound, Hold };
const char* to_string(EvidencePolicy p);
/// Inverse of to_string ("charge", "lower_bound", "hold"); false for an unknown name.
bool parse_evidence_policy(const std::string& name, EvidencePolicy& out);

struct ChargingOptions {
  /// Silence [s] after which a vehicle's trip closes; its next fix starts a new trip (new id). The
  /// on-board unit sends a fix a second while driving and goes quiet when the ignition is off; 5 min
  /// is longer than any traffic-light or jam stop with the engine on that still sends, and shorter
  /// than a stop for an errand, so a parked vehicle ends its trip and charges are settled promptly.
  double trip_silence_s = 300.0;
  /// Longest step [s] between consecutive matched fixes still measured as driven (evidence good or
  /// degraded). At 1 Hz, losing one or two epochs in a street canyon is routine; 3 s at 15 m/s is
  /// 45 m, less than a London block, so the shortest path is the driven one.
  double max_fix_interval_s = 3.0;
  /// Longest step [s] bridged along the network path (evidence bridged): a tunnel, an underpass or a
  /// dense canyon without matched fixes. 60 s at urban speeds (8-14 m/s) is 0.5-0.8 km, a few blocks,
  /// where the shortest path is still the likely one; longer gaps are flagged and not charged.
  double bridge_max_s = 60.0;
  /// Longest network distance [m] bridged, whatever the time: beyond ~1 km the alternatives to the
  /// shortest path through a city grid differ by more than a block, so the path is a guess.
  double bridge_max_m = 1000.0;
  /// Highest plausible average speed [m/s] over a step (network distance / time); a step that needs
  /// more is a gap (a mismatched segment or a jump), never charged. 70 m/s (252 km/h) is above any
  /// road vehicle on a city network: it rejects teleports, not fast drivers.
  double max_speed_mps = 70.0;
  /// Added to max_speed_mps x dt when routing a step [m]: the along-track noise at both ends and a
  /// fix matched to the cross street at a junction add a few metres to a short step.
  double route_slack_m = 20.0;
  /// Movement [m] along the network below which a vehicle is taken as standing: the matched
  /// position of a parked or queued vehicle jitters by a metre or two per fix, which summed over
  /// minutes at 1 Hz would be charged as driving. The vehicle's charged position advances only
  /// once it is this far from it; at most this much is lost per stop, in the driver's favour.
  double stationary_deadband_m = 3.0;
  /// A hop between consecutive matched positions at most this long (straight line) whose forward
  /// network route is longer than the hop plus detour_slack_m is noise, not driving: a stopped
  /// vehicle's fix falling a metre behind on a one-way street or a roundabout (the forward route
  /// to it is the whole loop: 70 m charged per jitter), a junction fix labelled just past the exit
  /// taken next. The position moves to the new fix uncharged: at most this much lost per event, in
  /// the driver's favour. 20 m: above the along-track noise of a matched fix (a few metres), below
  /// the shortest loop a vehicle can drive (a mini-roundabout's ~40 m), and 1 s of driving at 72 km/h.
  double detour_max_hop_m = 20.0;
  /// A step whose two fixes both report a speed (the tracking filter's Doppler velocity) below
  /// this [m/s] is standing, whatever the matched positions say: a parked vehicle's matched
  /// position wanders by +-2 m along the road, beyond the deadband, and each wander was charged
  /// (a vehicle parked 3 minutes was charged 74 m). Doppler speed noise is ~0.1 m/s; 0.5 m/s is
  /// below any driving, and a vehicle creeping slower loses at most 0.5 m per second of it.
  double stopped_speed_mps = 0.5;
  /// A step along one segment running against the tracking filter's velocity at both its fixes,
  /// each faster than this [m/s], is along-track noise: poor fixes (HPL 25-40 m) fall 10-20 m
  /// behind the previous one while the vehicle drives on, and each back-and-forth was charged both
  /// ways (+5-13 % on the worst vehicles). The charged position waits where it is until the fixes
  /// pass it. Only within a segment: at a junction the velocity turns before the route does. A
  /// U-turn slows through zero, below 2 m/s; after it the velocity agrees with the step again.
  double reverse_speed_mps = 2.0;
  /// Route length beyond the hop that marks the detour as noise. 30 m: a junction's geometry makes
  /// the real path up to ~10 m longer than the chord between two fixes; a loop adds ~40 m or more.
  double detour_slack_m = 30.0;

  // Evidence thresholds: a fix is good when it meets all four (docs/tolling.md, "Evidence classes and
  // policies").
  /// Largest horizontal protection level [m]. 25 m: above it a fix cannot tell neighbouring parallel
  /// streets or the two sides of a zone boundary street apart. An unknown HPL (<= 0) fails.
  double max_hpl_m = 25.0;
  /// Smallest map-matching margin (best vs second-best candidate). 0 disables the test: the margin's
  /// scale depends on the matcher's method (residual difference or log-likelihood lead), so the
  /// operator sets it for the method in use.
  double min_road_margin = 0.0;
  /// Fewest satellites used: 5 = 4 unknowns plus one redundant measurement, the least with which
  /// RAIM can check the fix at all.
  int min_nsat = 5;
  /// Fewest line-of-sight satellites judged by the Urban Trench; 0 disables the test. An unknown
  /// count (-1) never fails it.
  int min_trench_los = 0;

  /// Policy for metres with degraded evidence. lower_bound by default: a charge should never exceed
  /// what the evidence proves.
  EvidencePolicy degraded_policy = EvidencePolicy::LowerBound;
  /// Policy for bridged metres. charge by default: a bridge is short and follows the network.
  EvidencePolicy bridged_policy = EvidencePolicy::Charge;
  /// Uncertainty [m] deducted at a record end whose fix has no protection level (lower_bound): twice
  /// max_hpl_m, as an unknown error is not smaller than the largest one accepted as good.
  double unknown_uncertainty_m = 50.0;

  /// How the path is made; the decoder's options (its max_gap_s is bridge_max_s: a longer gap
  /// breaks the path, as with fix_steps).
  PathMethod path_method = PathMethod::Decoded;
  matching::RouteDecoderOptions route;
  /// Decoded path: the log max-marginal lead of the decoded route over any other, at both ends of
  /// a step, from which its metres are good evidence (the route is certain, whatever each fix's
  /// protection level says). 3 (20 : 1) keeps a service road 5 m beside the main road, or the
  /// two directions of a stopped vehicle, degraded until the fixes tell them apart.
  double certain_margin = 3.0;
  /// A step whose rival route (from the rival state at either end) is as long as the decoded one,
  /// within the larger of these, has a certain length though its label is not: 2 m (a junction's
  /// geometry) or 5 % of the step.
  double certain_length_m = 2.0;
  double certain_length_fraction = 0.05;
  /// One sigma of the tracking filter's horizontal speed [m/s] (Doppler): 0.1 m/s, as
  /// stopped_speed_mps says. A degraded decoded step's lower bound is at least its mean speed less
  /// three sigmas, times its duration.
  double doppler_speed_sigma_mps = 0.1;

  /// Empty when valid, else what is wrong (the first problem found).
  std::string validate() const;
  bool IsValid(std::string* why) const;
};

}  // namespace urbantoll::charging
