"""ROS 2 message definitions (ros2msg) of the recorded topics, as rosbag2 writes them.

Each entry is the type's definition followed by those of the types it uses,
separated by a line of 80 "=" and "MSG: pkg/Type" (the format of rosbag2's
MCAP storage). The text is ROS 2 Jazzy's (common_interfaces 5.3.6,
rcl_interfaces 2.0.3) with comments stripped: the fields, types and constants
are those a ROS 2 node publishes, so rosbag2 and Foxglove decode them as such.
"""

from __future__ import annotations

__all__ = ["MSGDEFS"]

_SEP = "=" * 80 + "\n"
_HEADER_DEPS = (
    _SEP
    + "MSG: std_msgs/Header\n"
    + "builtin_interfaces/Time stamp\n"
    + "string frame_id\n"
    + _SEP
    + "MSG: builtin_interfaces/Time\n"
    + "int32 sec\n"
    + "uint32 nanosec\n"
)
"""The definitions a message with a ``std_msgs/Header`` carries after its own."""

MSGDEFS: dict[str, str] = {
    "std_msgs/String": ("string data\n"),
    "std_msgs/Float64": ("float64 data\n"),
    "sensor_msgs/CompressedImage": (
        "std_msgs/Header header\nstring format\nuint8[] data\n" + _HEADER_DEPS
    ),
    "sensor_msgs/Image": (
        "std_msgs/Header header\n"
        "uint32 height\n"
        "uint32 width\n"
        "string encoding\n"
        "uint8 is_bigendian\n"
        "uint32 step\n"
        "uint8[] data\n" + _HEADER_DEPS
    ),
    "sensor_msgs/JointState": (
        "std_msgs/Header header\n"
        "string[] name\n"
        "float64[] position\n"
        "float64[] velocity\n"
        "float64[] effort\n" + _HEADER_DEPS
    ),
    "geometry_msgs/PoseStamped": (
        "std_msgs/Header header\n"
        "Pose pose\n"
        + _HEADER_DEPS
        + "================================================================================\n"
        "MSG: geometry_msgs/Pose\n"
        "Point position\n"
        "Quaternion orientation\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Point\n"
        "float64 x\n"
        "float64 y\n"
        "float64 z\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Quaternion\n"
        "float64 x 0\n"
        "float64 y 0\n"
        "float64 z 0\n"
        "float64 w 1\n"
    ),
    "geometry_msgs/Vector3Stamped": (
        "std_msgs/Header header\n"
        "Vector3 vector\n"
        + _HEADER_DEPS
        + "================================================================================\n"
        "MSG: geometry_msgs/Vector3\n"
        "float64 x\n"
        "float64 y\n"
        "float64 z\n"
    ),
    "geometry_msgs/WrenchStamped": (
        "std_msgs/Header header\n"
        "Wrench wrench\n"
        + _HEADER_DEPS
        + "================================================================================\n"
        "MSG: geometry_msgs/Wrench\n"
        "Vector3 force\n"
        "Vector3 torque\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Vector3\n"
        "float64 x\n"
        "float64 y\n"
        "float64 z\n"
    ),
    "visualization_msgs/MarkerArray": (
        "Marker[] markers\n"
        "================================================================================\n"
        "MSG: visualization_msgs/Marker\n"
        "int32 ARROW=0\n"
        "int32 CUBE=1\n"
        "int32 SPHERE=2\n"
        "int32 CYLINDER=3\n"
        "int32 LINE_STRIP=4\n"
        "int32 LINE_LIST=5\n"
        "int32 CUBE_LIST=6\n"
        "int32 SPHERE_LIST=7\n"
        "int32 POINTS=8\n"
        "int32 TEXT_VIEW_FACING=9\n"
        "int32 MESH_RESOURCE=10\n"
        "int32 TRIANGLE_LIST=11\n"
        "int32 ARROW_STRIP=12\n"
        "int32 ADD=0\n"
        "int32 MODIFY=0\n"
        "int32 DELETE=2\n"
        "int32 DELETEALL=3\n"
        "std_msgs/Header header\n"
        "string ns\n"
        "int32 id\n"
        "int32 type\n"
        "int32 action\n"
        "geometry_msgs/Pose pose\n"
        "geometry_msgs/Vector3 scale\n"
        "std_msgs/ColorRGBA color\n"
        "builtin_interfaces/Duration lifetime\n"
        "bool frame_locked\n"
        "geometry_msgs/Point[] points\n"
        "std_msgs/ColorRGBA[] colors\n"
        "string texture_resource\n"
        "sensor_msgs/CompressedImage texture\n"
        "UVCoordinate[] uv_coordinates\n"
        "string text\n"
        "string mesh_resource\n"
        "MeshFile mesh_file\n"
        "bool mesh_use_embedded_materials\n"
        + _HEADER_DEPS
        + "================================================================================\n"
        "MSG: geometry_msgs/Pose\n"
        "Point position\n"
        "Quaternion orientation\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Point\n"
        "float64 x\n"
        "float64 y\n"
        "float64 z\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Quaternion\n"
        "float64 x 0\n"
        "float64 y 0\n"
        "float64 z 0\n"
        "float64 w 1\n"
        "================================================================================\n"
        "MSG: geometry_msgs/Vector3\n"
        "float64 x\n"
        "float64 y\n"
        "float64 z\n"
        "================================================================================\n"
        "MSG: std_msgs/ColorRGBA\n"
        "float32 r\n"
        "float32 g\n"
        "float32 b\n"
        "float32 a\n"
        "================================================================================\n"
        "MSG: builtin_interfaces/Duration\n"
        "int32 sec\n"
        "uint32 nanosec\n"
        "================================================================================\n"
        "MSG: sensor_msgs/CompressedImage\n"
        "std_msgs/Header header\n"
        "string format\n"
        "uint8[] data\n"
        "================================================================================\n"
        "MSG: visualization_msgs/UVCoordinate\n"
        "float32 u\n"
        "float32 v\n"
        "================================================================================\n"
        "MSG: visualization_msgs/MeshFile\n"
        "string filename\n"
        "uint8[] data\n"
    ),
    "diagnostic_msgs/DiagnosticArray": (
        "std_msgs/Header header\n"
        "DiagnosticStatus[] status\n"
        + _HEADER_DEPS
        + "================================================================================\n"
        "MSG: diagnostic_msgs/DiagnosticStatus\n"
        "byte OK=0\n"
        "byte WARN=1\n"
        "byte ERROR=2\n"
        "byte STALE=3\n"
        "byte level\n"
        "string name\n"
        "string message\n"
        "string hardware_id\n"
        "KeyValue[] values\n"
        "================================================================================\n"
        "MSG: diagnostic_msgs/KeyValue\n"
        "string key\n"
        "string value\n"
    ),
}
