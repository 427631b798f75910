// Zone clipping per piece: the piece is one straight line, so arc length along the clip's polyline
// is distance along the piece, and a point's along and time follow linearly (sub_piece).
#include "tolling/charging/zone_tracker.hpp"

#include <algorithm>

namespace urbantoll::charging {

namespace {

// Clip ends closer than this to a piece end [m] are at the end: PlanarZones is exact to 1e-6 m.
constexpr double kEndTolerance_m = 1e-6;

}  // namespace

ZoneTracker::ZoneTracker(const map::RoadNetwork& network, const zones::PlanarZones& zones)
    : network_(network), zones_(zones), state_(zones.size(), State::Unknown) {}

void ZoneTracker::break_path() { std::fill(state_.begin(), state_.end(), State::Unknown); }

void ZoneTracker::cross(std::uint32_t zone, bool enter, const TimedPiece& piece, double s_m,
                        std::vector<ZoneEvent>& out) {
  ZoneEvent e;
  e.kind = enter ? ZoneEvent::Kind::Enter : ZoneEvent::Kind::Exit;
  e.zone = zone;
  e.piece = sub_piece(piece, s_m, s_m);
  e.en_m = network_.point_en(piece.piece.key, e.piece.piece.from_along_m);
  out.push_back(e);
  state_[zone] = enter ? State::Inside : State::Outside;
}

void ZoneTracker::clip(const TimedPiece& piece, std::vector<ZoneEvent>& out) {
  const double len = piece.piece.length_m();
  if (!(len > 0.0)) return;
  const Eigen::Vector2d line[2] = {network_.point_en(piece.piece.key, piece.piece.from_along_m),
                                   network_.point_en(piece.piece.key, piece.piece.to_along_m)};
  intervals_.clear();
  zones_.clip(line, intervals_);
  touched_.assign(state_.size(), false);
  for (const zones::ZoneInterval& iv : intervals_) {
    const std::uint32_t z = iv.zone;
    if (z >= state_.size() || !(iv.to_m > iv.from_m)) continue;
    const double from = std::clamp(iv.from_m, 0.0, len), to = std::clamp(iv.to_m, 0.0, len);
    const bool at_start = from <= kEndTolerance_m;
    if (!touched_[z] && state_[z] == State::Inside && !at_start)
      cross(z, false, piece, 0.0, out);  // left at a node
    touched_[z] = true;
    const bool continues = at_start && state_[z] == State::Inside;
    if (!continues && (!at_start || state_[z] == State::Outside))
      cross(z, true, piece, at_start ? 0.0 : from, out);
    ZoneEvent part;
    part.zone = z;
    part.piece = sub_piece(piece, at_start ? 0.0 : from, to >= len - kEndTolerance_m ? len : to);
    part.starts_visit = !continues;
    out.push_back(part);
    state_[z] = State::Inside;
    if (to < len - kEndTolerance_m) cross(z, false, piece, to, out);
  }
  for (std::uint32_t z = 0; z < state_.size(); ++z) {
    if (touched_[z]) continue;
    if (state_[z] == State::Inside) cross(z, false, piece, 0.0, out);  // left exactly at the piece start
    state_[z] = State::Outside;
  }
}

}  // namespace urbantoll::charging
