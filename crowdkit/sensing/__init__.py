"""2D LiDAR simulation of a robot in a recorded crowd: ray casting, occlusion, blind
spots (D4.3 §2.2.6).

- :mod:`~crowdkit.sensing.lidar`: ``lidar_scan`` (exact ray–circle / ray–segment casting) and
  the body models (``circle_bodies``, ``leg_bodies``).
- :mod:`~crowdkit.sensing.occlusion`: occ_i = 1 - h_i / a_i per pedestrian, D4.3's severity
  categories and their summary per dataset and distance bin.
- :mod:`~crowdkit.sensing.blindspot`: the exact blind-spot grid B of a scan.
- :mod:`~crowdkit.sensing.robot`: choose the pedestrians the robot replaces, replace one and
  scan the crowd.
- :mod:`~crowdkit.sensing.plot`: Figure 21 (imported on its own, it needs matplotlib).
"""

from crowdkit.sensing.blindspot import blind_spot_grid, scene_grid, window_grid
from crowdkit.sensing.lidar import (
    NO_HIT,
    WALL_HIT,
    BodyCircles,
    Scan,
    circle_bodies,
    leg_bodies,
    lidar_scan,
)
from crowdkit.sensing.occlusion import (
    CATEGORIES,
    occlusion_category,
    occlusion_from_counts,
    occlusion_table,
    summarize_occlusion,
)
from crowdkit.sensing.robot import (
    LidarSensor,
    RobotReplacement,
    choose_robots,
    headings_from_velocity,
    replace_with_robot,
    sense_crowd,
    sense_crowd_each,
    walked_distance,
)

__all__ = [
    "NO_HIT", "WALL_HIT", "BodyCircles", "Scan", "circle_bodies", "leg_bodies", "lidar_scan",
    "CATEGORIES", "occlusion_category", "occlusion_from_counts", "occlusion_table",
    "summarize_occlusion", "blind_spot_grid", "scene_grid", "window_grid", "RobotReplacement",
    "LidarSensor", "choose_robots",
    "headings_from_velocity", "replace_with_robot", "sense_crowd", "sense_crowd_each",
    "walked_distance",
]
