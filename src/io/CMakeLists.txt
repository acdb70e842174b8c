# Result files, trajectory export (TUM) and ROS 1 bags. Bag support is required: it needs Debian's
# rosbag_storage and the ROS message headers, which scripts/install-deps.sh installs.
set(rosbag_missing)
foreach(header rosbag/bag.h nav_msgs/Odometry.h tf2_msgs/TFMessage.h)
  string(MAKE_C_IDENTIFIER ${header} header_id)
  find_path(ROS_HEADER_DIR_${header_id} ${header})
  if(NOT ROS_HEADER_DIR_${header_id})
    list(APPEND rosbag_missing ${header})
  endif()
endforeach()
set(rosbag_libraries rosbag_storage roscpp_serialization rostime cpp_common console_bridge boost_system)
foreach(lib ${rosbag_libraries})
  find_library(ROSBAG_LIB_${lib} ${lib})
  if(NOT ROSBAG_LIB_${lib})
    list(APPEND rosbag_missing lib${lib})
  endif()
endforeach()
if(rosbag_missing)
  list(JOIN rosbag_missing ", " rosbag_missing_text)
  message(FATAL_ERROR "carbench: ROS 1 bag support (src/io) needs rosbag_storage and the ROS message headers; "
                      "not found: ${rosbag_missing_text}. Run scripts/install-deps.sh.")
endif()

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
target_include_directories(carbench_io SYSTEM PRIVATE ${ROS_HEADER_DIR_rosbag_bag_h} ${ros_extra_includes})
foreach(lib ${rosbag_libraries})
  target_link_libraries(carbench_io PRIVATE ${ROSBAG_LIB_${lib}})
endforeach()
# The generated ROS message headers use std::allocator<void>::rebind, removed in C++20: the one
# file that includes them is compiled as C++17 (its header is plain C++17 as well).
set_source_files_properties(ros_bag.cc PROPERTIES COMPILE_OPTIONS "-std=c++17")
