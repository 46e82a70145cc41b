"""Topic names and message types of the imgnav convention, and how foreign types are recognised."""

from __future__ import annotations

from typing import Final

IMAGE_TOPIC: Final = "/camera/image/compressed"
CAMERA_INFO_TOPIC: Final = "/camera/camera_info"
HEAD_TOPIC: Final = "/head/joint_states"
ODOM_TOPIC: Final = "/odom"
TF_TOPIC: Final = "/tf"
FRAME_ID_TOPIC: Final = "/imgnav/frame_id"
TRUTH_POSE_TOPIC: Final = "/ground_truth/pose"
TRUTH_MASK_TOPIC: Final = "/ground_truth/floor_mask"
TRUTH_RANGE_TOPIC: Final = "/ground_truth/range"

PAN_JOINT: Final = "head_pan_joint"
TILT_JOINT: Final = "head_tilt_joint"
ODOM_FRAME: Final = "odom"
BASE_FRAME: Final = "base_link"

COMPRESSED_IMAGE_TYPES: Final = frozenset(
    {"sensor_msgs/msg/CompressedImage", "sensor_msgs/CompressedImage", "foxglove.CompressedImage"}
)
RAW_IMAGE_TYPES: Final = frozenset({"sensor_msgs/msg/Image", "sensor_msgs/Image", "foxglove.RawImage"})
IMAGE_TYPES: Final = COMPRESSED_IMAGE_TYPES | RAW_IMAGE_TYPES
CALIBRATION_TYPES: Final = frozenset(
    {"sensor_msgs/msg/CameraInfo", "sensor_msgs/CameraInfo", "foxglove.CameraCalibration"}
)
ODOM_TYPES: Final = frozenset({"nav_msgs/msg/Odometry", "nav_msgs/Odometry"})
JOINT_TYPES: Final = frozenset({"sensor_msgs/msg/JointState", "sensor_msgs/JointState"})
TF_TYPES: Final = frozenset({"tf2_msgs/msg/TFMessage", "tf2_msgs/TFMessage"})
STRING_TYPES: Final = frozenset({"std_msgs/msg/String", "std_msgs/String"})
LASER_SCAN_TYPES: Final = frozenset({"sensor_msgs/msg/LaserScan", "sensor_msgs/LaserScan"})
POSE_STAMPED_TYPES: Final = frozenset({"geometry_msgs/msg/PoseStamped", "geometry_msgs/PoseStamped"})
