add_executable(lift_keypoints lift_keypoints.cc)
target_link_libraries(lift_keypoints PRIVATE monocap::monocap)
add_executable(track_video track_video.cc)
target_link_libraries(track_video PRIVATE monocap::monocap)
