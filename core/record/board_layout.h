// Geometry of the calibration boards in their own frame (mm, z = 0), shared by the detector,
// the calibration and the simulator that prints them.
//
// chessboard: inner corners (j s, i s). circles_asymmetric: circle centres ((2j + i%2) s, i s),
// OpenCV's layout. dual_circles: two asymmetric grids of cols x rows; pattern 0 (white discs on
// a black plate spanning [-s, 2 cols s] x [-s, rows s]) at the origin, pattern 1 (black discs on
// the white board) shifted along x by DualOffsetMm. The board's points are pattern 0's, then
// pattern 1's.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "core/record/rig.h"

namespace tubescope {

std::vector<Eigen::Vector3d> BoardPoints(const Board& board);
// Points per pattern (cols x rows; the whole board except for dual_circles).
int PatternPointCount(const Board& board);
// dual_circles: x offset of pattern 1's first circle from pattern 0's.
double DualOffsetMm(const Board& board);
// The simulator's discs: the board's circle_diameter_mm, else 0.6 square_mm.
double SimDiscDiameterMm(const Board& board);
// The rectangle [u0, u1] x [v0, v1] spanned by the board's points.
void BoardPointExtent(const Board& board, double* u0, double* v0, double* u1, double* v1);

}  // namespace tubescope
