// A mission's outputs beside the run: path.csv holds each leg's planned path (closed forms of a
// line and an arc), and the totals' cross-track statistics are those of every row the legs ran.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ddmr/mission/mission.hpp"
#include "ddmr/mission/mission_output.hpp"

namespace ddmr {
namespace {

/// path.csv's rows as (leg, x, y).
struct PathPoint {
  int leg;
  double x, y;
};

std::vector<PathPoint> parse_path_csv(const std::string& text, std::string& header) {
  std::istringstream in(text);
  std::getline(in, header);
  std::vector<PathPoint> out;
  std::string line;
  while (std::getline(in, line)) {
    PathPoint p{};
    char c1 = 0, c2 = 0;
    std::istringstream ls(line);
    ls >> p.leg >> c1 >> p.x >> c2 >> p.y;
    EXPECT_TRUE(ls && c1 == ',' && c2 == ',') << line;
    out.push_back(p);
  }
  return out;
}

TEST(MissionPathCsv, HoldsEachLegsPlannedPathAtItsSpacing) {
  // leg 0: a 2 m line from the origin along x; leg 1: a left arc of radius 1 through pi/2 from
  // (2, 0), so on the circle about (2, 1), ending at (3, 1)
  const MissionSpec m = load_mission_text(
      "[follower]\ntype = \"ideal\"\n"
      "[[leg]]\nsegments = [{type = \"line\", length = 2.0}]\n"
      "[[leg]]\nsegments = [{type = \"arc\", radius = 1.0, angle = 1.5707963267948966}]\n",
      "m.toml");
  std::string header;
  const std::vector<PathPoint> pts = parse_path_csv(path_csv(m), header);
  EXPECT_EQ(header, "leg,x_m,y_m");
  std::map<int, std::vector<PathPoint>> by_leg;
  for (const PathPoint& p : pts) by_leg[p.leg].push_back(p);
  ASSERT_EQ(by_leg.size(), 2u);
  // n - 1 equal steps of at most 2 cm: 2 m is 100 steps, pi/2 m is ceil(78.54) = 79 steps
  ASSERT_EQ(by_leg[0].size(), 101u);
  ASSERT_EQ(by_leg[1].size(), 80u);
  // the line: y = 0, x in equal steps of exactly 2 cm (the shortest round-trip text: 1e-12)
  for (std::size_t k = 0; k < by_leg[0].size(); ++k) {
    EXPECT_NEAR(by_leg[0][k].y, 0.0, 1e-12);
    EXPECT_NEAR(by_leg[0][k].x, 0.02 * static_cast<double>(k), 1e-12);
  }
  // the arc: on the unit circle about (2, 1), chords of at most 2 cm, from (2, 0) to (3, 1)
  const std::vector<PathPoint>& arc = by_leg[1];
  for (const PathPoint& p : arc) EXPECT_NEAR(std::hypot(p.x - 2.0, p.y - 1.0), 1.0, 1e-12);
  for (std::size_t k = 1; k < arc.size(); ++k)
    EXPECT_LE(std::hypot(arc[k].x - arc[k - 1].x, arc[k].y - arc[k - 1].y), kPathCsvSpacing + 1e-12);
  EXPECT_NEAR(arc.front().x, 2.0, 1e-12);
  EXPECT_NEAR(arc.front().y, 0.0, 1e-12);
  EXPECT_NEAR(arc.back().x, 3.0, 1e-12);
  EXPECT_NEAR(arc.back().y, 1.0, 1e-12);
}

/// Every row's leg and cross-track error.
class CrossTrackRows final : public MissionSink {
 public:
  void on_row(const MissionRow& r) override {
    leg.push_back(r.leg);
    cross_track.push_back(r.cross_track_m);
  }
  std::vector<int> leg;
  std::vector<double> cross_track;
};

TEST(MissionTotals, CrossTrackRmsOfOneLegIsThatOfItsRows) {
  // a rounded corner under pure pursuit: the robot cuts it, so the errors are not 0
  const MissionSpec m = load_mission_text("[[leg]]\nwaypoints = [[1.5, 0.0], [1.5, 1.0]]\n", "m.toml");
  CrossTrackRows rows;
  const MissionResult r = run_mission(m, &rows);
  ASSERT_TRUE(r.ok()) << r.failure;
  double sum_sq = 0.0, max = 0.0;
  for (double e : rows.cross_track) {
    sum_sq += e * e;
    max = std::max(max, std::abs(e));
  }
  ASSERT_GT(max, 1e-3);
  // one leg, no dwell: every row it ran went to the sink; the sums differ in rounding only
  EXPECT_EQ(r.legs[0].cross_track_rows, rows.cross_track.size());
  EXPECT_NEAR(r.cross_track_rms_m(), std::sqrt(sum_sq / static_cast<double>(rows.cross_track.size())),
              1e-12);
  EXPECT_EQ(r.cross_track_max_m(), max);
}

TEST(MissionTotals, CrossTrackRmsWeightsEachLegByItsRows) {
  // leg 0 with a dwell, then leg 1: every run after the first leaves its first row out of the
  // time series (it repeats the run before's last row) but takes it into its statistics
  const MissionSpec m = load_mission_text(
      "[[leg]]\nwaypoints = [[1.5, 0.0], [1.5, 1.0]]\ndwell = 0.5\n"
      "[[leg]]\nwaypoints = [[0.0, 1.0]]\n",
      "m.toml");
  CrossTrackRows rows;
  const MissionResult r = run_mission(m, &rows);
  ASSERT_TRUE(r.ok()) << r.failure;
  ASSERT_EQ(r.legs.size(), 2u);
  std::size_t n0 = 0, n1 = 0;
  for (int l : rows.leg) (l == 0 ? n0 : n1) += 1;
  EXPECT_EQ(r.legs[0].cross_track_rows, n0 + 1);  // the dwell's first row
  EXPECT_EQ(r.legs[1].cross_track_rows, n1 + 1);  // leg 1's first row
  const double a = r.legs[0].cross_track_rms_m, b = r.legs[1].cross_track_rms_m;
  const double n0r = static_cast<double>(n0 + 1), n1r = static_cast<double>(n1 + 1);
  EXPECT_NEAR(r.cross_track_rms_m(), std::sqrt((a * a * n0r + b * b * n1r) / (n0r + n1r)), 1e-12);
  EXPECT_EQ(r.cross_track_max_m(), std::max(r.legs[0].cross_track_max_m, r.legs[1].cross_track_max_m));
  // summary.json carries them, and the battery's start only with a battery
  const nlohmann::json j = mission_summary_json(m, r);
  EXPECT_EQ(j["totals"]["cross_track_rms_m"].get<double>(), r.cross_track_rms_m());
  EXPECT_EQ(j["totals"]["cross_track_max_m"].get<double>(), r.cross_track_max_m());
  EXPECT_TRUE(j["totals"]["soc_start"].is_null());
}

}  // namespace
}  // namespace ddmr
