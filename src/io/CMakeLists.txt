# Result files, trajectory export (TUM) and ROS 1 bags. The bag part is optional: it needs Debian's
# rosbag_storage and the ROS message headers (scripts/install-deps.sh installs them); without them
# carbench builds without carbench_io and the `--bag` commands.
option(CARBENCH_WITH_ROSBAG "Build ROS 1 bag support (src/io) when rosbag_storage is found" ON)
if(NOT CARBENCH_WITH_ROSBAG)
  return()
endif()

find_path(ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(ROS_MSGS_INCLUDE_DIR nav_msgs/Odometry.h)
find_path(TF2_MSGS_INCLUDE_DIR tf2_msgs/TFMessage.h)
set(rosbag_libraries rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_system)
set(rosbag_found TRUE)
foreach(lib ${rosbag_libraries})
  find_library(ROSBAG_LIB_${lib} ${lib})
  if(NOT ROSBAG_LIB_${lib})
    set(rosbag_found FALSE)
  endif()
endforeach()
if(NOT ROSBAG_INCLUDE_DIR OR NOT ROS_MSGS_INCLUDE_DIR OR NOT TF2_MSGS_INCLUDE_DIR OR NOT rosbag_found)
  message(STATUS "carbench: rosbag_storage or ROS message headers not found; building without src/io (run scripts/install-deps.sh)")
  return()
endif()
message(STATUS "carbench: ROS 1 bag support (src/io) enabled")

carbench_add_library(io
  SOURCES ros_bag.cc bag_recorder.cc bag_score.cc tum.cc bag_calibration.cc bag_replay.cc bag_scans.cc
  PUBLIC_DEPS carbench::scenario carbench::estimation
  PRIVATE_DEPS fmt::fmt)
# The rosbag headers include these folders by their bare names (Debian 12 layout).
set(ros_extra_includes)
foreach(dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  if(IS_DIRECTORY /usr/include/${dir})
    list(APPEND ros_extra_includes /usr/include/${dir})
  endif()
endforeach()
target_include_directories(carbench_io SYSTEM PRIVATE ${ROSBAG_INCLUDE_DIR} ${ros_extra_includes})
foreach(lib ${rosbag_libraries})
  target_link_libraries(carbench_io PRIVATE ${ROSBAG_LIB_${lib}})
endforeach()
# The generated ROS message headers use std::allocator<void>::rebind, removed in C++20: the one
# file that includes them is compiled as C++17 (its header is plain C++17 as well).
set_source_files_properties(ros_bag.cc PROPERTIES COMPILE_OPTIONS "-std=c++17")
