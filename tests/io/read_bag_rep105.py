#!/usr/bin/python3
"""Reads a carbench bag with Debian's rosbag Python package and prints, as JSON, what the C++ test
checks against REP-105 and ROS practice: map -> odom against the localization pose composed with
inverse(odom -> base_link), the pose topic's type and covariance, the latching header of /map,
/clock, the first header stamp of every topic and the wheel odometry covariance.
Usage: read_bag_rep105.py BAG POSE_TOPIC"""
import json
import math
import sys

import rosbag


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def compose(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def inverse(a):
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def first_stamp(msg):
    if hasattr(msg, "header"):
        return msg.header.stamp.to_sec()
    if hasattr(msg, "transforms"):
        return min(t.header.stamp.to_sec() for t in msg.transforms)
    if hasattr(msg, "clock"):
        return msg.clock.to_sec()
    return None  # no stamp (geometry_msgs/Twist, std_msgs/String)


def main():
    bag_file, pose_topic = sys.argv[1], sys.argv[2]
    out = {"first_stamp": {}, "zero_stamps": {}}
    with rosbag.Bag(bag_file) as bag:
        info = bag.get_type_and_topic_info()
        out["types"] = {t: v.msg_type for t, v in info.topics.items()}
        # The connection headers as rosbag record writes them ("latching": "1" on a latched topic).
        out["latching"] = {}
        for c in bag._get_connections():
            value = c.header.get("latching", b"0")
            out["latching"][c.topic] = value.decode() if isinstance(value, bytes) else value
        tf, poses, clock, wheel = {}, {}, [], []
        for topic, msg, t in bag.read_messages():
            stamp = first_stamp(msg)
            if stamp is not None:
                out["first_stamp"].setdefault(topic, stamp)
                if stamp == 0.0:
                    out["zero_stamps"][topic] = out["zero_stamps"].get(topic, 0) + 1
            if topic == "/tf":
                frames = {(tr.header.frame_id, tr.child_frame_id): tr for tr in msg.transforms}
                mo, ob = frames[("map", "odom")], frames[("odom", "base_link")]
                tf[mo.header.stamp.to_nsec()] = [(x.transform.translation.x, x.transform.translation.y,
                                                  yaw(x.transform.rotation)) for x in (mo, ob)]
            elif topic == pose_topic:
                p = msg.pose.pose
                poses[msg.header.stamp.to_nsec()] = ((p.position.x, p.position.y, yaw(p.orientation)),
                                                     list(msg.pose.covariance), msg.header.frame_id)
            elif topic == "/clock":
                clock.append([msg.clock.to_sec(), t.to_sec()])
            elif topic == "/wheel_odom":
                wheel.append([list(msg.pose.covariance), list(msg.twist.covariance)])
    # map -> odom against pose * inverse(odom -> base_link), at the stamps both have.
    worst, largest, matched = 0.0, 0.0, 0
    for stamp, (mo, ob) in tf.items():
        largest = max(largest, math.hypot(mo[0], mo[1]), abs(mo[2]))
        if stamp not in poses:
            continue
        expected = compose(poses[stamp][0], inverse(ob))
        worst = max(worst, math.hypot(mo[0] - expected[0], mo[1] - expected[1]), abs(wrap(mo[2] - expected[2])))
        matched += 1
    out["map_to_odom"] = {"largest": largest, "worst_vs_composition": worst, "matched": matched, "tf": len(tf)}
    if poses:
        last = poses[max(poses)]
        out["pose"] = {"count": len(poses), "frame": last[2], "last_covariance": last[1]}
    out["clock"] = clock
    if wheel:
        out["wheel_odom"] = {"first": wheel[0], "last": wheel[-1]}
    print(json.dumps(out))


main()
