# tubescope_uncertainty: the parts of a measurement's sigma: calibrations drawn from their
# covariance, points moved to where a drawn calibration puts them, the matching sigma.
tubescope_library(uncertainty
  SOURCES
    uncertainty.cc
  PUBLIC_DEPS
    tubescope::calibration tubescope::record
  PRIVATE_DEPS
    opencv_calib3d)
