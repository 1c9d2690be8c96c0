#include "usvt/common/version.hpp"

namespace usvt {

const char* version() {
  return USVT_VERSION;
}

}  // namespace usvt
