#include "usvt/geometry/assignment.hpp"
