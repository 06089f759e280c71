#include "acquisition/sim/true_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "calibration/rectification.h"

namespace tubescope::sim {

Calibration TrueCalibration(const SimRig& rig) {
  Calibration c;
  for (const SimCamera& cam : rig.cameras()) {
    CameraCalibration cc;
    cc.id = cam.id;
    cc.image_size = cv::Size(cam.intrinsics.width, cam.intrinsics.height);
    cv::eigen2cv(Eigen::Matrix3d(cam.intrinsics.K()), cc.K);
    cc.dist = cv::Mat(1, 5, CV_64F, const_cast<double*>(cam.intrinsics.dist.data())).clone();
    cc.T_world_cam = cam.T_world_cam;
    c.cameras.push_back(cc);
  }
  for (const StereoPair& p : rig.rig().pairs) {
    PairCalibration pc;
    pc.id = p.id;
    const CameraCalibration& l = c.cameras[p.left];
    const CameraCalibration& r = c.cameras[p.right];
    pc.left = l.id;
    pc.right = r.id;
    pc.T_right_left = r.T_world_cam.inverse() * l.T_world_cam;
    pc.baseline_mm = pc.T_right_left.translation().norm();
    const Rectification rect =
        RectifyPair(l.K, l.dist, r.K, r.dist, l.image_size, pc.T_right_left);
    pc.R1 = rect.R1, pc.R2 = rect.R2, pc.P1 = rect.P1, pc.P2 = rect.P2, pc.Q = rect.Q;
    c.pairs.push_back(pc);
  }
  return c;
}

}  // namespace tubescope::sim
