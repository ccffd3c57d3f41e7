#pragma once
// Wall-floor boundaries from line structure (issue 8; the wall lines of Li et
// al., seed 001): a wall of the floor's colour is floor to the colour model,
// but where it meets the floor there is a long straight step edge — the wall
// receives other light than the floor. Grout, tape and carpet lines are
// ridges (the floor on both sides) and are removed before the steps are
// found. A column gives a candidate where its lowest step is its only one up
// to the horizon (one surface from there up, as a wall above its base: a seam
// between floor tiles of two shades has the far wall's base above it); lines
// are fitted through the candidates, and the step must hold along the whole
// line with the same sign, near it and beyond any ridge left.
#include <vector>

#include <opencv2/core.hpp>

namespace sightline::detail {

struct WallBaseOptions {
  double minStep = 4;          // grey levels between the two sides
  double minLength = 0.1;      // of the image width
  double maxAngleDeg = 70;     // steeper segments (door frames, legs) are not bases
  int offset = 3;              // half-resolution pixels to each side where the step is measured
};

struct WallBase {
  cv::Point a, b;  // image end points, a.x < b.x
  double step;     // median grey-level difference, upper side minus lower side
};

// Long straight step edges below the horizon (horizonRow per full column;
// rows above it are ignored), found on the ridge-free half image of
// ridgeFreeHalf (safe_region_check.hpp; its row 0 at full row `top`); end
// points in full-resolution coordinates.
std::vector<WallBase> findWallBases(const cv::Mat1b& half, int top, const std::vector<int>& horizonRow, int fullWidth,
                                    const WallBaseOptions& opt, std::vector<int>& sums);

}  // namespace sightline::detail
