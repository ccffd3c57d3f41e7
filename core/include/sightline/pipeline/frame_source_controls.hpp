#pragma once
// Camera controls of a local (V4L2) camera (issue 11): auto exposure, auto
// white balance, gain, frame size and rate — a colour floor model needs the
// automatic ones off. The GUI's panel talks to this interface only, so that a
// test can hand it a fake device. Property ids are cv::CAP_PROP_*.
#include <memory>
#include <optional>
#include <string>

namespace sightline {

class CameraControls {
 public:
  virtual ~CameraControls() = default;
  virtual std::string device() const = 0;
  // true if the device took the value (it may still round it: read it back).
  virtual bool set(int property, double value) = 0;
  // The device's value, nullopt if it does not report this property.
  virtual std::optional<double> get(int property) const = 0;
};

// V4L2's values of cv::CAP_PROP_AUTO_EXPOSURE (V4L2_CID_EXPOSURE_AUTO) as OpenCV passes them through.
constexpr double kV4l2ExposureManual = 1, kV4l2ExposureAuto = 3;

// The controls of the local camera most recently opened by openCamera while it
// is open (nullptr otherwise). Calls are serialised with the capture thread's reads.
std::shared_ptr<CameraControls> activeCameraControls();

}  // namespace sightline
