// Paths in the plane for missions: straight lines, circular arcs and turns in place, placed one
// after another from a start pose, either as segments or as waypoints whose corners are rounded by
// arcs (docs/mission.md, "Paths").
//
//   line:  length l;            heading constant, curvature 0
//   arc:   radius rho, angle a; curvature a / |a| / rho (> 0 turns left), length rho |a|
//   turn:  angle a in place;    length 0 (a rest, a rotation, a rest: its own limits)
//
// s is the arc length along the driven segments (turns add none). The heading is continuous
// inside a run of lines and arcs; where the geometry forces a jump (a waypoint corner with
// corner_radius 0, a first waypoint off the start heading) a turn in place is inserted and listed
// in Path::notes().
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace ddmr {

/// A pose in the world frame: the axle midpoint and the heading.
struct Pose2 {
  double x = 0.0;        ///< m
  double y = 0.0;        ///< m
  double heading = 0.0;  ///< rad, counter-clockwise from the x axis
};

enum class SegmentKind { line, arc, turn };

/// One segment of a path, placed in the world.
struct PathSegment {
  SegmentKind kind = SegmentKind::line;
  Pose2 start;             ///< pose at the segment's start
  double length = 0.0;     ///< arc length, m; 0 for a turn
  double curvature = 0.0;  ///< signed, 1/m (> 0 turns left); arc only, 0 otherwise
  double angle = 0.0;      ///< heading change over the segment, rad (arc: curvature * length)
  double s_start = 0.0;    ///< arc length along the path at the segment's start, m
  /// Index of the user's segment or waypoint it came from (for messages); -1 if inserted.
  int source = -1;
  /// cos and sin of start.heading, set by Path's constructor (pose_along on a line then needs
  /// no trigonometry; NaN: not set, computed where needed).
  double cos_start = std::numeric_limits<double>::quiet_NaN();
  double sin_start = std::numeric_limits<double>::quiet_NaN();
};

/// A relative segment as a user gives it (NaN = not given).
struct SegmentSpec {
  SegmentKind kind = SegmentKind::line;
  double length = std::numeric_limits<double>::quiet_NaN();  ///< line, m (> 0)
  double radius = std::numeric_limits<double>::quiet_NaN();  ///< arc, m (> 0)
  double angle = std::numeric_limits<double>::quiet_NaN();   ///< arc or turn, rad, signed (!= 0)
};

/// The point of a path nearest to a query point, with the errors of a pose against it.
struct PathProjection {
  double s = 0.0;              ///< arc length of the nearest point, m
  double cross_track = 0.0;    ///< signed distance, m (> 0: the point is left of the path)
  double heading_error = 0.0;  ///< pose heading - path heading there, wrapped to (-pi, pi]
  std::size_t segment = 0;     ///< index of the segment the nearest point is on
  /// (point - nearest) along the path direction, m: 0 (to rounding) at an interior nearest point,
  /// nonzero where the nearest point is an end of the window (cross_track is then the lateral
  /// part of point - nearest, not the whole distance).
  double along_track = 0.0;
};

/// A path: segments in order, each starting where the one before ends.
class Path {
 public:
  Path() = default;
  Path(std::vector<PathSegment> segments, std::vector<std::string> notes);

  const std::vector<PathSegment>& segments() const { return segments_; }
  /// Arc length of the driven segments, m.
  double length() const {
    return segments_.empty() ? 0.0 : segments_.back().s_start + segments_.back().length;
  }
  Pose2 start() const;
  Pose2 end() const;
  /// Pose at arc length s (clamped to [0, length()]) and the signed curvature there (1/m); at a
  /// turn's s, the pose after the turn. On a segment boundary, the later segment's curvature.
  Pose2 pose_at(double s, double* curvature = nullptr) const;
  /// The nearest point of the driven segments to (x, y) with s in [s_lo, s_hi] (a window keeps a
  /// path that crosses itself unambiguous), and the errors of the pose against it.
  PathProjection project(const Pose2& p, double s_lo, double s_hi) const;
  /// The smallest s >= s_from at which the driven path is at distance `radius` from (x, y): the
  /// exact intersection of the circle with the lines and arcs. nullopt if the path ends first.
  std::optional<double> circle_intersection(double x, double y, double radius, double s_from) const;
  /// Where the heading could not be kept continuous, one line each ("waypoint 3: a 90 deg corner
  /// with corner_radius 0: a turn in place").
  const std::vector<std::string>& notes() const { return notes_; }
  /// The path mirrored about the x axis of its start frame (y -> -y, angles and curvatures
  /// negated).
  Path mirrored() const;

 private:
  std::vector<PathSegment> segments_;
  std::vector<std::string> notes_;
};

/// An angle wrapped to (-pi, pi], rad.
double wrap_angle(double a);

/// (cos, sin) of the segment's start heading (cached by Path, else computed).
inline void start_direction(const PathSegment& seg, double& c, double& s) {
  if (!std::isnan(seg.cos_start)) {
    c = seg.cos_start;
    s = seg.sin_start;
    return;
  }
  c = std::cos(seg.start.heading);
  s = std::sin(seg.start.heading);
}

/// The pose on one segment at u in [0, seg.length] from its start (closed form; for a turn, the
/// pose before it at u <= 0 and after it at u > 0).
Pose2 pose_along(const PathSegment& seg, double u);

/// Places the segments one after another from `start`. Throws std::invalid_argument naming the
/// segment ("segment 2: radius must be > 0; got -1").
Path path_from_segments(const Pose2& start, const std::vector<SegmentSpec>& specs);

/// A polyline from `start` through the points (x, y), m; a first point equal to the start
/// position (within 1e-9 m) is dropped. Each inner corner is rounded by the arc of radius
/// corner_radius tangent to both sides (0 = a sharp corner: stop, turn in place). A corner whose
/// tangent length does not fit in the sides is an error naming the waypoint, as are repeated
/// points. Throws std::invalid_argument ("waypoint 3: ...").
Path path_from_waypoints(const Pose2& start, const std::vector<std::array<double, 2>>& points,
                         double corner_radius);

}  // namespace ddmr
