#include "usvt/geometry/camera_model.hpp"
