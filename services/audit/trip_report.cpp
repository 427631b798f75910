#include "audit/trip_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/charges_csv.hpp"
#include "gnss/core/constants.hpp"
#include "tolling/map/local_frame.hpp"

namespace urbantoll::audit {
namespace {

using gnss::kDegToRad;
using gnss::kRadToDeg;

/// Metres per degree of latitude on a sphere of the WGS-84 equatorial radius: the report's
/// equirectangular projection is for drawing a few kilometres, where its distortion is invisible.
constexpr double kMetresPerDegree = gnss::kWgs84A_m * gnss::kPi / 180.0;
/// Blank border around the drawn extent, as a share of its size.
constexpr double kPadShare = 0.08;
/// The smallest extent drawn [m]: a single fix still shows its street.
constexpr double kMinExtent_m = 100.0;

struct LatLon {
  double lat = 0.0, lon = 0.0;  // degrees
};

/// Degrees in, SVG pixels out (north up), fitted to the extent of the points it was given.
class Canvas {
 public:
  void include(const LatLon& p) {
    min_ = {std::min(min_.lat, p.lat), std::min(min_.lon, p.lon)};
    max_ = {std::max(max_.lat, p.lat), std::max(max_.lon, p.lon)};
  }
  bool empty() const { return min_.lat > max_.lat; }
  /// Fixes the projection; call once all points are included.
  void fit(int width_px, int height_px) {
    if (empty()) include({0.0, 0.0});
    width_ = width_px;
    height_ = height_px;
    center_ = {(min_.lat + max_.lat) / 2, (min_.lon + max_.lon) / 2};
    cos_lat_ = std::max(std::cos(center_.lat * kDegToRad), 1e-6);
    const double w_m = std::max((max_.lon - min_.lon) * cos_lat_ * kMetresPerDegree, kMinExtent_m);
    const double h_m = std::max((max_.lat - min_.lat) * kMetresPerDegree, kMinExtent_m);
    px_per_m_ = std::min(width_px / (w_m * (1 + 2 * kPadShare)), height_px / (h_m * (1 + 2 * kPadShare)));
  }
  /// Whether p lies within margin_m of the drawn extent.
  bool near(const LatLon& p, double margin_m) const {
    const double dlat = margin_m / kMetresPerDegree, dlon = dlat / cos_lat_;
    return p.lat >= min_.lat - dlat && p.lat <= max_.lat + dlat && p.lon >= min_.lon - dlon &&
           p.lon <= max_.lon + dlon;
  }
  std::string xy(const LatLon& p) const {
    const double x = width_ / 2.0 + (p.lon - center_.lon) * cos_lat_ * kMetresPerDegree * px_per_m_;
    const double y = height_ / 2.0 - (p.lat - center_.lat) * kMetresPerDegree * px_per_m_;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f,%.1f", x, y);
    return buf;
  }
  std::string cxcy(const LatLon& p) const {
    const std::string s = xy(p);
    const auto comma = s.find(',');
    return "cx=\"" + s.substr(0, comma) + "\" cy=\"" + s.substr(comma + 1) + "\"";
  }
  double metres_per_px() const { return 1.0 / px_per_m_; }

 private:
  LatLon min_{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  LatLon max_{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  LatLon center_;
  double cos_lat_ = 1.0, px_per_m_ = 1.0;
  int width_ = 0, height_ = 0;
};

/// A road map's east/north metres as degrees.
class MapDegrees {
 public:
  explicit MapDegrees(const map::RoadNetwork& roads) : roads_(roads), frame_(roads.map().origin) {}
  LatLon node(std::uint32_t index) const { return at(roads_.map().nodes.at(index).en_m); }
  LatLon at(const Eigen::Vector2d& en_m) const {
    const gnss::Geodetic g = frame_.to_geodetic(en_m);
    return {g.lat_rad * kRadToDeg, g.lon_rad * kRadToDeg};
  }
  /// The point along_m from the segment's from end (clamped to the segment).
  LatLon along(const map::RoadSegment& s, double along_m) const {
    const auto& a = roads_.map().nodes.at(s.from_node).en_m;
    const auto& b = roads_.map().nodes.at(s.to_node).en_m;
    const double u = s.length_m > 0 ? std::clamp(along_m / s.length_m, 0.0, 1.0) : 0.0;
    return at(a + u * (b - a));
  }

 private:
  const map::RoadNetwork& roads_;
  map::LocalFrame frame_;
};

LatLon fix_position(const store::FixRecord& f) { return {f.lat, f.lon}; }

/// The evidence class drawn for each fix: that of the first charge whose span holds it, "none" else.
std::vector<std::string> fix_classes(const TripExplanation& trip) {
  std::vector<std::string> out(trip.fixes.size(), "none");
  for (const auto& c : trip.charges)
    for (std::size_t i = c.first_fix; i < c.first_fix + c.fix_count && i < out.size(); ++i)
      if (out[i] == "none") out[i] = charging::to_string(c.record.evidence);
  return out;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

class Page {
 public:
  Page(const TripExplanation& trip, const TripReportInputs& in, const TripReportOptions& opt)
      : trip_(trip), in_(in), opt_(opt) {
    if (in.roads) degrees_.emplace(*in.roads);
  }

  std::string render() {
    fit();
    std::ostringstream svg;
    svg << "<svg id=\"map\" width=\"" << opt_.width_px << "\" height=\"" << opt_.height_px
        << "\" viewBox=\"0 0 " << opt_.width_px << ' ' << opt_.height_px << "\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
    zones(svg);
    roads(svg);
    matched_path(svg);
    fixes(svg);
    crossings(svg);
    svg << "</svg>\n";
    return head() + svg.str() + legend() + table() + verdict() + tail();
  }

 private:
  void fit() {
    for (const auto& f : trip_.fixes) canvas_.include(fix_position(f));
    for (const auto& c : trip_.charges)
      for (const auto& x : c.detail.crossings) canvas_.include({x.lat_deg, x.lon_deg});
    if (canvas_.empty())  // no fixes: show the zones
      for (const auto& z : in_.zones)
        for (const auto& p : z.polygons)
          for (const auto& v : p.outer) canvas_.include({v.y(), v.x()});
    canvas_.fit(opt_.width_px, opt_.height_px);
  }

  /// SVG path data of closed rings (lon/lat degrees).
  std::string ring_path(const zones::Zone::Ring& ring) const {
    std::string d;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      d += i == 0 ? 'M' : 'L';
      d += canvas_.xy({ring[i].y(), ring[i].x()});
    }
    d += 'Z';
    return d;
  }

  void zones(std::ostringstream& svg) const {
    svg << "<g id=\"zone-boundary\">\n";
    for (const auto& z : in_.zones) {
      std::string d;
      for (const auto& p : z.polygons) {
        d += ring_path(p.outer);
        for (const auto& hole : p.holes) d += ring_path(hole);
      }
      svg << "<path class=\"zone\" data-zone=\"" << html_escape(z.id) << "\" d=\"" << d
          << "\" fill=\"#0050ff\" fill-opacity=\"0.06\" fill-rule=\"evenodd\" stroke=\"#0050ff\" "
             "stroke-width=\"4\"><title>zone "
          << html_escape(z.id);
      if (!z.name.empty()) svg << " (" << html_escape(z.name) << ")";
      svg << "</title></path>\n";
    }
    svg << "</g>\n";
  }

  void roads(std::ostringstream& svg) {
    svg << "<g id=\"roads\">\n";
    if (degrees_) {
      std::size_t drawn = 0;
      for (const auto& s : in_.roads->map().segments) {
        const LatLon a = degrees_->node(s.from_node), b = degrees_->node(s.to_node);
        if (!canvas_.near(a, opt_.roads_margin_m) && !canvas_.near(b, opt_.roads_margin_m)) continue;
        if (drawn++ == opt_.max_road_segments) {
          roads_cut_ = true;
          break;
        }
        const std::string p = canvas_.xy(a), q = canvas_.xy(b);
        svg << "<line class=\"road\" data-segment=\"" << html_escape(s.id) << "\" x1=\""
            << p.substr(0, p.find(',')) << "\" y1=\"" << p.substr(p.find(',') + 1) << "\" x2=\""
            << q.substr(0, q.find(',')) << "\" y2=\"" << q.substr(q.find(',') + 1)
            << "\" stroke=\"#b0b0b0\" stroke-width=\"2\"><title>"
            << html_escape(s.id + (s.name.empty() ? "" : " " + s.name)) << "</title></line>\n";
      }
    }
    svg << "</g>\n";
  }

  void polyline(std::ostringstream& svg, const std::vector<LatLon>& points, const std::string& segment,
                const char* css) const {
    if (points.size() < 2) return;
    svg << "<polyline class=\"" << css << "\" data-segment=\"" << html_escape(segment) << "\" points=\"";
    for (const auto& p : points) svg << canvas_.xy(p) << ' ';
    svg << "\" fill=\"none\" stroke=\"#e0007a\" stroke-width=\"5\" stroke-linecap=\"round\"/>\n";
  }

  void matched_path(std::ostringstream& svg) {
    svg << "<g id=\"matched-path\">\n";
    if (degrees_) {
      for (const auto& c : trip_.charges)
        for (const auto& piece : c.detail.path) {
          const auto key = in_.roads->key_of(piece.segment);
          if (!key) {
            ++unknown_segments_;
            continue;
          }
          const auto& s = in_.roads->segment(*key);
          polyline(svg, {degrees_->along(s, piece.from_m), degrees_->along(s, piece.to_m)}, piece.segment,
                   "path-piece");
        }
    } else {  // without the map: through the fixes matched to a segment, per charge
      for (const auto& c : trip_.charges) {
        std::vector<LatLon> points;
        for (std::size_t i = c.first_fix; i < c.first_fix + c.fix_count; ++i)
          if (!trip_.fixes[i].segment.empty()) points.push_back(fix_position(trip_.fixes[i]));
        polyline(svg, points, "", "path-piece path-from-fixes");
      }
    }
    svg << "</g>\n";
  }

  void fixes(std::ostringstream& svg) const {
    const auto classes = fix_classes(trip_);
    svg << "<g id=\"fixes\">\n";
    for (std::size_t i = 0; i < trip_.fixes.size(); ++i) {
      const auto& f = trip_.fixes[i];
      svg << "<circle class=\"fix ev-" << classes[i] << "\" " << canvas_.cxcy(fix_position(f))
          << " r=\"3.5\"><title>" << service::iso_utc_ms(f.time_ns) << ' ' << html_escape(f.status) << ' '
          << html_escape(f.mode) << " hpl " << fixed(f.hpl, 1) << " m, " << f.nsat << " sats"
          << (f.segment.empty() ? "" : ", on " + html_escape(f.segment)) << " (" << classes[i]
          << ")</title></circle>\n";
    }
    svg << "</g>\n";
  }

  void crossings(std::ostringstream& svg) const {
    svg << "<g id=\"crossings\">\n";
    for (const auto& c : trip_.charges)
      for (const auto& x : c.detail.crossings)
        svg << "<circle class=\"crossing " << (x.kind == "enter" ? "enter" : "exit") << "\" "
            << canvas_.cxcy({x.lat_deg, x.lon_deg}) << " r=\"7\"><title>" << html_escape(x.kind) << ' '
            << html_escape(c.record.zone) << ' ' << service::iso_utc_ms(x.t_ns) << "</title></circle>\n";
    svg << "</g>\n";
  }

  std::string head() const {
    const std::string title = "Trip " + html_escape(trip_.trip) + " of " + html_escape(trip_.vehicle);
    return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
           "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src "
           "'unsafe-inline'; "
           "script-src 'unsafe-inline'\">\n<title>" +
           title +
           "</title>\n<script>window.addEventListener('error', function (e) {"
           " var r = document.documentElement;"
           " r.setAttribute('data-errors', (r.getAttribute('data-errors') || '') + e.message + ';'); "
           "});</script>\n"
           "<style>body{font-family:sans-serif;margin:16px;color:#222}table{border-collapse:collapse}"
           "td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}td.num{text-align:right}"
           ".ev-good{fill:#1a9850}.ev-degraded{fill:#f08c00}.ev-bridged{fill:#7b52ab}.ev-entry{fill:#4575b4}"
           ".ev-none{fill:#777777}.crossing{fill:none;stroke:#000000;stroke-width:2.5}"
           ".crossing.exit{stroke-dasharray:3 2}.broken{color:#c00000;font-weight:bold}.intact{color:#1a7030}"
           "svg{border:1px solid #ccc}</style>\n</head>\n<body>\n<h1 id=\"title\">" +
           title + "</h1>\n";
  }

  std::string legend() const {
    std::string notes =
        "<p id=\"legend\">Fixes by the evidence of the charge they back: "
        "<span style=\"color:#1a9850\">good</span>, <span style=\"color:#f08c00\">degraded</span>, "
        "<span style=\"color:#7b52ab\">bridged</span>, <span style=\"color:#777777\">outside any "
        "charge</span>; matched path in magenta, zone boundary in blue, crossings as rings "
        "(dashed: exit). Scale: " +
        fixed(canvas_.metres_per_px(), 4) + " m per pixel. " + std::to_string(trip_.fixes.size()) + " fixes.";
    if (trip_.fixes_truncated) notes += " <b>Fixes cut at the report's limit.</b>";
    if (roads_cut_) notes += " <b>Roads cut at " + std::to_string(opt_.max_road_segments) + " segments.</b>";
    if (!in_.roads) notes += " No road map given: the path is drawn through the matched fixes.";
    if (unknown_segments_ > 0)
      notes +=
          " <b>" + std::to_string(unknown_segments_) + " path pieces name segments not in the road map.</b>";
    return notes + "</p>\n";
  }

  std::string table() const {
    std::string t =
        "<h2>Charges</h2>\n<table id=\"charges\">\n<tr><th>zone</th><th>band</th><th>evidence</th>"
        "<th>distance [m]</th><th>amount (minor units)</th><th>currency</th><th>status</th><th>start "
        "(UTC)</th>"
        "<th>end (UTC)</th><th>fixes</th><th>evidence counts</th><th>chain index</th></tr>\n";
    for (const auto& c : trip_.charges) {
      const auto& r = c.record;
      std::string counts;
      for (const auto& [name, n] : c.detail.evidence_counts)
        counts += (counts.empty() ? "" : ", ") + html_escape(name) + " " + std::to_string(n);
      if (!c.detail_error.empty()) counts = "unreadable detail: " + html_escape(c.detail_error);
      t += "<tr class=\"charge\"><td>" + html_escape(r.zone) + "</td><td>" + html_escape(r.band) +
           "</td><td>" + charging::to_string(r.evidence) + "</td><td class=\"num\">" +
           fixed(r.distance_m, 1) + "</td><td class=\"num\">" + std::to_string(r.amount_minor) + "</td><td>" +
           html_escape(r.currency) + "</td><td>" + charging::to_string(r.status) + "</td><td>" +
           service::iso_utc_ms(r.start_ns) + "</td><td>" + service::iso_utc_ms(r.end_ns) +
           "</td><td class=\"num\">" + std::to_string(c.fix_count) + "</td><td>" + counts +
           "</td><td class=\"num\">" + std::to_string(r.chain_index) + "</td></tr>\n";
    }
    if (trip_.charges.empty()) t += "<tr><td colspan=\"12\">no charge for this trip</td></tr>\n";
    return t + "</table>\n";
  }

  std::string verdict() const {
    const auto& v = trip_.chain;
    std::string text =
        v.intact ? "intact: " + std::to_string(v.records) + " records verified"
                 : "BROKEN at index " + std::to_string(v.first_bad_index) + ": " + html_escape(v.reason);
    return "<h2>Hash chain of " + html_escape(trip_.vehicle) + "</h2>\n<p id=\"chain-verdict\" class=\"" +
           (v.intact ? "intact" : "broken") + "\">" + text + "</p>\n";
  }

  static std::string tail() {
    return "<script>(function () { var r = document.documentElement;"
           " r.setAttribute('data-fix-circles', String(document.querySelectorAll('#fixes "
           "circle.fix').length));"
           " r.setAttribute('data-path-pieces', String(document.querySelectorAll('#matched-path "
           "polyline').length));"
           " r.setAttribute('data-scripts', String(document.scripts.length));"
           " r.setAttribute('data-ready', '1'); })();</script>\n</body>\n</html>\n";
  }

  const TripExplanation& trip_;
  const TripReportInputs& in_;
  const TripReportOptions& opt_;
  std::optional<MapDegrees> degrees_;
  Canvas canvas_;
  bool roads_cut_ = false;
  std::size_t unknown_segments_ = 0;
};

}  // namespace

std::string TripReportOptions::validate() const {
  if (!(roads_margin_m >= 0.0)) return "roads_margin_m must be >= 0";
  if (width_px < 100 || height_px < 100) return "the map must be at least 100 x 100 pixels";
  return {};
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string render_trip_report(const TripExplanation& trip, const TripReportInputs& inputs,
                               const TripReportOptions& options) {
  if (const std::string why = options.validate(); !why.empty())
    throw std::invalid_argument("trip report: " + why);
  return Page(trip, inputs, options).render();
}

}  // namespace urbantoll::audit
