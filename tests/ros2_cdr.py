"""The ROS 2 export read back as ROS 2 would: the YAML's JointTrajectory built with ROS 2 Humble's
message types (rosbags) and round-tripped through CDR, shared by the CLI and library tests."""

from __future__ import annotations

import numpy as np
from rosbags.typesys import Stores, get_typestore

NAME = "trajectory_msgs/msg/JointTrajectory"


def cdr_round_trip(d: dict):
    """The JointTrajectory message of ``d`` (the exported YAML, loaded), serialised to CDR and
    deserialised again."""
    ts = get_typestore(Stores.ROS2_HUMBLE)
    T = ts.types
    msg = T[NAME](
        header=T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](**d["header"]["stamp"]),
            frame_id=d["header"]["frame_id"],
        ),
        joint_names=d["joint_names"],
        points=[
            T["trajectory_msgs/msg/JointTrajectoryPoint"](
                positions=np.array(p["positions"], dtype=np.float64),
                velocities=np.array(p["velocities"], dtype=np.float64),
                accelerations=np.array(p["accelerations"], dtype=np.float64),
                effort=np.array(p["effort"], dtype=np.float64),
                time_from_start=T["builtin_interfaces/msg/Duration"](**p["time_from_start"]),
            )
            for p in d["points"]
        ],
    )
    return ts.deserialize_cdr(ts.serialize_cdr(msg, NAME), NAME)
