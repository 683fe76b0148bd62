"""What ``cavs-tasks sim-node`` and ``cavs-tasks camera-node`` call: their options and mains.

Importing this module loads neither rclpy, OpenCV nor the simulator (the CLI builds
its parser from :func:`add_sim_node_arguments` and :func:`add_camera_node_arguments`
on every start); the heavy modules are imported inside the functions. A run over
ROS 2 is assembled by :func:`cavs_tasks.runtime.session.ros2_runner`.
"""

from __future__ import annotations

import argparse

from cavs_tasks.arguments import image_size, integer, number
from cavs_tasks.nodes.sources import camera_source

__all__ = [
    "add_camera_node_arguments",
    "add_sim_node_arguments",
    "camera_node_main",
    "sim_node_main",
]


def add_sim_node_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``cavs-tasks sim-node`` to ``parser``."""
    parser.add_argument("--config", help="ROS 2 names/QoS YAML (default: the packaged one)")
    parser.add_argument("--scene", help="a scene YAML file (default: the packaged Fig. 10 plate)")
    parser.add_argument("--seed", type=integer(0), default=0, help="simulator seed (default 0)")
    parser.add_argument(
        "--time-scale",
        type=number("", above=0.0, most=100.0),
        default=1.0,
        help="sim seconds per wall second (default 1: real time on the system clock); any "
        "other value publishes /clock, and clients need clock.use_sim_time: true",
    )
    parser.add_argument(
        "--sim-time",
        action="store_true",
        help="publish /clock and stamp in sim time even at --time-scale 1",
    )
    parser.add_argument(
        "--state-rate",
        type=number("Hz", above=0.0, most=1000.0),
        help="rate of the joint, TCP and finger states, Hz of sim time "
        "(default: the config's sim_node.state_rate_hz)",
    )
    parser.add_argument(
        "--camera-size",
        type=image_size,
        default="320x240",
        help="fingertip camera resolution WIDTHxHEIGHT (default 320x240)",
    )
    parser.add_argument(
        "--duration",
        type=number("s", above=0.0),
        help="stop after this many seconds of sim time (default: run until SIGINT or SIGTERM)",
    )
    parser.add_argument(
        "--camera-latency",
        type=number("s", minimum=0.0, most=0.5),
        default=0.0,
        help="publish each frame this long after its capture, s of sim time, stamped with "
        "its capture time (default 0; a real camera and its transport take 0-67 ms)",
    )
    parser.add_argument(
        "--camera-side",
        action="store_true",
        help="also publish each frame's red area, measured here with the package's detector, "
        "on topics.red_area with its capture stamp (as camera-node does; read by the backend "
        "with cameras.measure: camera)",
    )
    parser.add_argument(
        "--operator-hands",
        action="store_true",
        help="a simulated person's hands on the arm: operator steps' announced motions "
        "(topics.operator_target) are made by hand, with the planar simulator's placement "
        "error and one correction, and each let-go is reported on topics.operator_done "
        "(for run --backend ros2 --manual --operator auto)",
    )
    parser.add_argument(
        "--person-error-scale",
        type=number("", minimum=0.0, most=10.0),
        help="with --operator-hands: both placement-error sigmas times this "
        "(default 1: 1 mm and 1.5 deg per axis)",
    )
    parser.add_argument(
        "--person-residual",
        type=number("", minimum=0.0, most=1.0),
        help="with --operator-hands: the part of each axis's error the one correction "
        "leaves (default 0.25; 1: no correction)",
    )
    parser.add_argument(
        "--no-camera",
        action="append",
        choices=("left", "right"),
        help="a fingertip camera that publishes nothing, as if unplugged (repeatable)",
    )


def sim_node_main(args: argparse.Namespace) -> int:
    """Run sim-node with parsed :func:`add_sim_node_arguments` options; the exit code.

    Raises:
        ConfigError: For a bad option or config file.
    """
    from cavs_tasks.nodes.sim_node import options_from_args, run_sim_node

    return run_sim_node(options_from_args(args))


def add_camera_node_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``cavs-tasks camera-node`` to ``parser``."""
    for finger in ("left", "right"):
        parser.add_argument(
            f"--{finger}",
            type=camera_source,
            metavar="SOURCE",
            help=f"the {finger} fingertip camera: a device index, a /dev/video path, or a "
            "video file (at least one of --left, --right)",
        )
    parser.add_argument("--config", help="ROS 2 names/QoS YAML (default: the packaged one)")
    parser.add_argument(
        "--size",
        type=image_size,
        default="320x240",
        help="WIDTHxHEIGHT every frame must have, px (default 320x240); asked of a device, "
        "and a frame of another size is rejected and reported, never resized",
    )
    parser.add_argument(
        "--rate",
        type=number("Hz", above=0.0, most=1000.0),
        help="frames per second asked of a device and the pace of a video file, Hz "
        "(default: the config's cameras.rate_hz, 30)",
    )
    parser.add_argument(
        "--images",
        choices=("raw", "jpeg", "off"),
        default="raw",
        help="image stream: sensor_msgs/Image (default), JPEG CompressedImage, or none; "
        "the red area is published for every frame in any case",
    )
    parser.add_argument(
        "--image-rate",
        type=number("Hz", above=0.0, most=1000.0),
        help="at most this many images per second per camera, Hz (default: every frame)",
    )
    parser.add_argument(
        "--fourcc",
        choices=("MJPG", "YUYV"),
        default="MJPG",
        help="the encoding asked of a V4L2 device (default MJPG)",
    )
    parser.add_argument(
        "--loop",
        action="store_true",
        help="a video file starts again at its end (default: it ends, and its camera "
        "reports STALE until the start service)",
    )
    parser.add_argument(
        "--calibration-dir",
        metavar="DIR",
        help="where the calibration records left.yaml and right.yaml are loaded from at "
        "start-up and saved to by the calibrate service",
    )
    parser.add_argument(
        "--calibration-frames",
        type=integer(1),
        help="frames a calibration takes the median of "
        "(default: the config's camera_node.calibration_frames, 30)",
    )
    parser.add_argument(
        "--duration",
        type=number("s", above=0.0),
        help="stop after this many seconds (default: run until SIGINT or SIGTERM)",
    )


def camera_node_main(args: argparse.Namespace) -> int:
    """Run camera-node with parsed :func:`add_camera_node_arguments` options; the exit code.

    Raises:
        ConfigError: For a bad option or config file.
        CalibrationError: For a refused calibration record.
    """
    from cavs_tasks.nodes.camera_node import options_from_args, run_camera_node

    return run_camera_node(options_from_args(args))
