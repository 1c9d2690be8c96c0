#include "usvt/geometry/iou.hpp"
