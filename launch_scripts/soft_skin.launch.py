"""ROS 2 launch file: the soft_skin node with its parameters.

    ros2 launch launch_scripts/soft_skin.launch.py scene:=urdf/panda_push.scene.toml \
        realtime_factor:=1.0 publish_rate_hz:=100.0 record_path:=run.mcap

The node is the `soft_skin` binary (cargo build --release); SOFT_SKIN_BIN overrides its path.
It takes ROS-style arguments, as `ros2 run` would give them.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.environ.get("SOFT_SKIN_BIN", os.path.join(HERE, "..", "target", "release", "soft_skin"))


def generate_launch_description():
    args = {
        "scene": os.path.join(HERE, "..", "urdf", "panda_push.scene.toml"),
        "node_name": "soft_skin",
        "namespace": "/",
        "realtime_factor": "1.0",
        "publish_rate_hz": "100.0",
        "command_timeout_s": "0.5",
        "record_path": "",
    }
    decl = [DeclareLaunchArgument(k, default_value=v) for k, v in args.items()]
    c = LaunchConfiguration
    node = ExecuteProcess(
        cmd=[
            BIN, "node", "--scene", c("scene"),
            "--ros-args",
            "-r", ["__node:=", c("node_name")],
            "-r", ["__ns:=", c("namespace")],
            "-p", ["realtime_factor:=", c("realtime_factor")],
            "-p", ["publish_rate_hz:=", c("publish_rate_hz")],
            "-p", ["command_timeout_s:=", c("command_timeout_s")],
            "-p", ["record_path:=", c("record_path")],
        ],
        output="screen",
        sigterm_timeout="5",
    )
    return LaunchDescription(decl + [node])
