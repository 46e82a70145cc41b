"""MCAP sessions in and out: the only place that imports ``mcap`` and its support packages.

Topic convention (what imgnav writes; what it looks for first when reading):

================================  ===============================  ===============================
topic                             message type                     content
================================  ===============================  ===============================
/camera/image/compressed          sensor_msgs/msg/CompressedImage  camera frames (JPEG or PNG)
/camera/camera_info               sensor_msgs/msg/CameraInfo       intrinsics, on change
/head/joint_states                sensor_msgs/msg/JointState       head_pan_joint, head_tilt_joint
/odom                             nav_msgs/msg/Odometry            wheel odometry, odom -> base_link
/tf                               tf2_msgs/msg/TFMessage           odom -> base_link
/imgnav/frame_id                  std_msgs/msg/String              frame id, stamped like its image
/ground_truth/pose                geometry_msgs/msg/PoseStamped    true pose (evaluation only)
================================  ===============================  ===============================
"""

from imgnav.adapters.mcap.reader import McapSession, TopicSelection, open_session
from imgnav.adapters.mcap.recover import recover_session
from imgnav.adapters.mcap.writer import ImageFormat, SessionWriter

__all__ = [
    "ImageFormat",
    "McapSession",
    "SessionWriter",
    "TopicSelection",
    "open_session",
    "recover_session",
]
