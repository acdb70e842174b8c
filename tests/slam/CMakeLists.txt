carbench_add_test(test_slam
  SOURCES synthetic_scans.cc test_pose_graph.cc test_icp.cc test_scan_context.cc test_grid.cc test_carmen.cc
          test_relations.cc test_reference_relations.cc test_correlative.cc test_lidar_slam.cc test_amcl.cc
  DEPS carbench::slam)
# The public SLAM data sets (README there) are found through test_support::sharedDataDir().

# End to end through the runner: short versions of the SLAM and AMCL scenarios pass their criteria.
carbench_add_test(test_slam_scenarios SOURCES test_slam_scenarios.cc DEPS carbench::scenario)
carbench_add_cli_test(slam_cli slam/slam_cli.cmake)
# eval-relations against a corrected log (matching, local / global relations, loop precision, bad input).
carbench_add_cli_test(eval_relations_cli slam/eval_relations_cli.cmake)
