# usvt::geometry: assignment solvers, box overlap conventions, camera/radar projection. No DDS.
add_library(usvt_geometry STATIC
  src/assignment.cpp
  src/iou.cpp
  src/camera_model.cpp
  src/geodesy.cpp
)
add_library(usvt::geometry ALIAS usvt_geometry)
target_include_directories(usvt_geometry PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(usvt_geometry PUBLIC usvt::common Eigen3::Eigen PRIVATE usvt::warnings)
set_target_properties(usvt_geometry PROPERTIES POSITION_INDEPENDENT_CODE ON)
