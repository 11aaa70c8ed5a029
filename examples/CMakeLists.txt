add_executable(lift_keypoints lift_keypoints.cc)
target_link_libraries(lift_keypoints PRIVATE monocap::monocap)
