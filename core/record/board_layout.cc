#include "core/record/board_layout.h"

namespace tubescope {

int PatternPointCount(const Board& b) { return b.cols * b.rows; }

double DualOffsetMm(const Board& b) {
  const double gap = b.gap_mm > 0. ? b.gap_mm : b.square_mm;
  return (2 * b.cols + 1) * b.square_mm + gap;
}

double SimDiscDiameterMm(const Board& b) {
  return b.circle_diameter_mm > 0. ? b.circle_diameter_mm : 0.6 * b.square_mm;
}

std::vector<Eigen::Vector3d> BoardPoints(const Board& b) {
  std::vector<Eigen::Vector3d> pts;
  const double s = b.square_mm;
  const int patterns = b.type == BoardType::kDualCircles ? 2 : 1;
  for (int k = 0; k < patterns; ++k) {
    const double x0 = k * (patterns == 2 ? DualOffsetMm(b) : 0.);
    for (int i = 0; i < b.rows; ++i) {
      for (int j = 0; j < b.cols; ++j) {
        if (b.type == BoardType::kChessboard) {
          pts.emplace_back(j * s, i * s, 0.);
        } else {
          pts.emplace_back(x0 + (2 * j + i % 2) * s, i * s, 0.);
        }
      }
    }
  }
  return pts;
}

void BoardPointExtent(const Board& b, double* u0, double* v0, double* u1, double* v1) {
  const double s = b.square_mm;
  *u0 = 0.;
  *v0 = 0.;
  *v1 = (b.rows - 1) * s;
  if (b.type == BoardType::kChessboard) {
    *u1 = (b.cols - 1) * s;
  } else {
    *u1 = (2 * (b.cols - 1) + 1) * s + (b.type == BoardType::kDualCircles ? DualOffsetMm(b) : 0.);
  }
}

}  // namespace tubescope
