"""ROS 2 message definitions (the ``.msg`` field lists) for the types CART logs.

MCAP's ``ros2msg`` schema encoding wants each schema as its definition followed by the
definitions of every type it uses, each after a separator line and ``MSG: pkg/Type``.
The standard types are spelled as ROS 2 defines them; the ``cart_msgs`` types are CART's
own (README, "Robotics logs").
"""

from __future__ import annotations

import re

DEFINITIONS: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "std_msgs/Float64": "float64 data",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    "geometry_msgs/PoseWithCovariance": "geometry_msgs/Pose pose\nfloat64[36] covariance",
    "geometry_msgs/Twist": "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular",
    "geometry_msgs/TwistWithCovariance": "geometry_msgs/Twist twist\nfloat64[36] covariance",
    "geometry_msgs/TwistStamped": "std_msgs/Header header\ngeometry_msgs/Twist twist",
    "geometry_msgs/Transform": "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation",
    "geometry_msgs/TransformStamped": "std_msgs/Header header\nstring child_frame_id\n"
                                      "geometry_msgs/Transform transform",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms",
    "nav_msgs/Odometry": "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
                         "geometry_msgs/TwistWithCovariance twist",
    "sensor_msgs/Image": "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
                         "uint8 is_bigendian\nuint32 step\nuint8[] data",
    "sensor_msgs/RegionOfInterest": "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
    "sensor_msgs/CameraInfo": "std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\n"
                              "float64[] d\nfloat64[9] k\nfloat64[9] r\nfloat64[12] p\nuint32 binning_x\n"
                              "uint32 binning_y\nsensor_msgs/RegionOfInterest roi",
    "sensor_msgs/JointState": "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
                              "float64[] effort",
    "sensor_msgs/Imu": "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
                       "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
                       "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
                       "float64[9] linear_acceleration_covariance",
    "sensor_msgs/PointField": "uint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n"
                              "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\n"
                              "uint8 datatype\nuint32 count",
    "sensor_msgs/PointCloud2": "std_msgs/Header header\nuint32 height\nuint32 width\n"
                               "sensor_msgs/PointField[] fields\nbool is_bigendian\nuint32 point_step\n"
                               "uint32 row_step\nuint8[] data\nbool is_dense",
    # CART's own: per-foot contact state, the decision, its realised cost, the ground's classes.
    "cart_msgs/FootContacts": "std_msgs/Header header\nstring[] name\nbool[] in_contact\nfloat64[] force\n"
                              "float64[] slip_speed",
    "cart_msgs/Decision": "std_msgs/Header header\nstring method\nint32 chosen\nfloat64 alpha\nfloat64 dh\n"
                          "bool blind\nfloat32[] scores\nfloat32[] context\nfloat64[] candidate_alpha\n"
                          "float64[] candidate_dh",
    "cart_msgs/DecisionCost": "std_msgs/Header header\nfloat64 cost\nfloat64 slip\nfloat64 tracking\n"
                              "float64 effort\nbool fell",
    "cart_msgs/SurfaceClass": "std_msgs/Header header\nstring visual\nstring physical",
}

_SEPARATOR = "=" * 80
_TYPE = re.compile(r"^([a-z_0-9]+/[A-Za-z0-9]+)(\[\d*\])?\s", re.MULTILINE)


def schema_name(short: str) -> str:
    """``sensor_msgs/Image`` -> ``sensor_msgs/msg/Image``, the name ROS 2 gives a schema."""
    package, name = short.split("/")
    return f"{package}/msg/{name}"


def _dependencies(short: str, seen: list[str]) -> list[str]:
    for used, _ in _TYPE.findall(DEFINITIONS[short]):
        if used not in seen:
            seen.append(used)
            _dependencies(used, seen)
    return seen


def schema_text(short: str) -> str:
    """The full ``ros2msg`` schema of ``short``: its fields, then each type it uses."""
    parts = [DEFINITIONS[short]]
    for used in _dependencies(short, []):
        parts.append(f"{_SEPARATOR}\nMSG: {used}\n{DEFINITIONS[used]}")
    return "\n".join(parts)
