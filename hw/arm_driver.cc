#include "hw/arm_driver.h"

namespace bodyspace::hw {

const char* ToString(DriverStatus status) {
  switch (status) {
    case DriverStatus::kOk:
      return "ok";
    case DriverStatus::kNotConnected:
      return "not connected";
    case DriverStatus::kConnectionLost:
      return "connection lost";
    case DriverStatus::kPointRefused:
      return "point refused";
    case DriverStatus::kTimeout:
      return "controller timeout";
    case DriverStatus::kProtocolError:
      return "protocol error";
    case DriverStatus::kControllerFault:
      return "controller fault";
    case DriverStatus::kUnsupported:
      return "unsupported";
  }
  return "unknown";
}

}  // namespace bodyspace::hw
