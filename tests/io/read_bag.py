#!/usr/bin/python3
"""Reads a bag with Debian's rosbag Python package and prints {topic: {"type", "count"}} as JSON,
plus the first /cmd_vel and /odometry/filtered values, so the C++ test can compare."""
import json
import sys

import rosbag

with rosbag.Bag(sys.argv[1]) as bag:
    info = bag.get_type_and_topic_info()
    out = {"topics": {t: {"type": v.msg_type, "count": v.message_count} for t, v in info.topics.items()}}
    for topic, msg, t in bag.read_messages(topics=["/odometry/filtered"]):
        out["last_odom"] = [msg.pose.pose.position.x, msg.pose.pose.position.y, t.to_sec(), msg.header.frame_id,
                            msg.child_frame_id]
    for topic, msg, t in bag.read_messages(topics=["/tf_static"]):
        out["tf_static"] = sorted(tr.child_frame_id for tr in msg.transforms)
    print(json.dumps(out))
