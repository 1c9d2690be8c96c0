#include "usvt/types/geometry.hpp"

namespace usvt {

const char* to_string(ObjectClass c) {
  switch (c) {
    case ObjectClass::kShip:
      return "ship";
    case ObjectClass::kBoat:
      return "boat";
    case ObjectClass::kVessel:
      return "vessel";
    case ObjectClass::kNone:
      return "none";
  }
  return "unknown";
}

}  // namespace usvt
