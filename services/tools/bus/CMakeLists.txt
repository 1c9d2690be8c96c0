# services/tools/bus: generic DDS bus access (discovery, type objects, raw CDR) shared by spy and record.
# usvt::bus: discovery from the built-in topics, XTypes type trees and their IDL text, raw-sample readers and
# a CDR decoder; no compiled message types needed.
add_library(usvt_bus STATIC
  src/types.cpp
  src/idl.cpp
  src/discovery.cpp
  src/reader.cpp
  src/cdr.cpp
)
add_library(usvt::bus ALIAS usvt_bus)
target_include_directories(usvt_bus PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_bus PUBLIC usvt::common usvt::dds CycloneDDS::ddsc PRIVATE usvt::warnings)
