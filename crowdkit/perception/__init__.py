"""What the robot perceives: a leg detector on the 2D scan, a multi-target tracker, MOT metrics.

D4.3 (2.2.6.1) runs crowd imputation on the output of a perception chain, a person detector on
the range scan (DR-SPAAM) and a constant-acceleration Kalman tracker.

- :mod:`~crowdkit.perception.detect`: ``detect_persons``, a classical geometric leg detector
  (jump segmentation, leg-sized segments, leg pairing); a stand-in for DR-SPAAM, not DR-SPAAM.
- :mod:`~crowdkit.perception.track`: ``Tracker`` / ``track_sequence``, constant-velocity (or
  D4.3's constant-acceleration) Kalman filters with gating, Hungarian association (confirmed
  tracks first), birth after n hits, kept 1 s and reported 0.25 s after the last hit.
- :mod:`~crowdkit.perception.evaluation`: detector precision/recall/centre error by distance,
  CLEAR-MOT and IDF1 counted by ``motmetrics``.
- :mod:`~crowdkit.perception.mot`: ``count_mot``, the same counts as motmetrics' (identical
  floats) in one compiled pass, per frame group too (docs/mot.md).
- :mod:`~crowdkit.perception.chain`: scan -> realism -> detector -> tracker for one robot.
- :mod:`~crowdkit.perception.plot`: the detector and tracker figures (needs matplotlib).
"""

from crowdkit.perception.chain import PerceptionParams, RobotPerception, perceive_robot
from crowdkit.perception.detect import Detections, DetectorParams, detect_persons
from crowdkit.perception.evaluation import clear_mot, match_points, summarize_detections
from crowdkit.perception.track import Tracker, TrackerParams, TrackFrame, track_sequence

__all__ = [
    "PerceptionParams", "RobotPerception", "perceive_robot", "DetectorParams", "Detections",
    "detect_persons", "clear_mot", "match_points", "summarize_detections", "Tracker",
    "TrackerParams", "TrackFrame", "track_sequence",
]
