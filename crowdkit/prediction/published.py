"""Published ETH/UCY best-of-K ADE/FDE (m), each with its source, its counting and how its protocol
differs from ours, for the tables that set them beside our numbers (docs/prediction.md).

``counting`` is "agent" (min over samples per pedestrian, ADE and FDE independently) or "window"
(Social-GAN's sample with the least summed error per window); ``ours`` names the row of our table
on the same counting (protocol, method, reduce). Averages are recomputed from the per-benchmark
values where a source gives them (``avg`` holds a source's own average only where it gives no
per-benchmark values). ``checked`` says how each number was verified.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from crowdkit.prediction.windows import BENCHMARKS


@dataclass(frozen=True)
class Published:
    method: str
    counting: str
    difference: str
    source: str
    checked: str
    values: dict[str, tuple[float, float]] = field(default_factory=dict)
    avg: tuple[float, float] | None = None
    ours: tuple[str, str, str] = ("socialways", "socialways", "best_of_k")
    k: int = 20

    @property
    def average(self) -> tuple[float, float]:
        """The mean over the five benchmarks of ``values``, else the source's ``avg``."""
        if len(self.values) == len(BENCHMARKS):
            return tuple(float(np.mean([self.values[b][i] for b in BENCHMARKS])) for i in range(2))
        return self.avg


PUBLISHED: tuple[Published, ...] = (
    Published(
        "Social-GAN SGAN-20VP-20, released models", "window",
        "the same leave-one-out files and 8 + 12 steps; windows with more than one fully tracked "
        "agent (our sgan protocol); the models use 'global' pooling, the paper 'local'",
        "agrimgupta92/sgan MODEL_ZOO.md (README: these models reproduce Table 1)",
        "read in the repository", ours=("sgan", "socialways", "best_of_k_window"),
        values={"eth": (0.77, 1.39), "hotel": (0.43, 0.88), "univ": (0.75, 1.50),
                "zara1": (0.34, 0.68), "zara2": (0.36, 0.73)}),
    Published(
        "Social-GAN paper, SGAN-20V-20 (Table 1 average)", "window",
        "the same leave-one-out files and 8 + 12 steps; windows with more than one fully tracked "
        "agent (our sgan protocol); the paper's own training runs",
        "Gupta et al., CVPR 2018, arXiv 1803.10892, Table 1",
        "the paper text could not be read here: 0.58 ADE is the ETH-UCY average listed for it by a "
        "benchmark aggregator, 0.58/1.18 the research notes' record of the SGAN-20V-20 row",
        avg=(0.58, 1.18), ours=("sgan", "socialways", "best_of_k_window")),
    Published(
        "Social-Ways paper", "agent",
        "the reference code's split: training and test inside one scene (first 4/5 of the frames / "
        "last 1/5), positions normalised by the whole file's extent; not leave-one-out",
        "Amirian et al., CVPRW 2019, arXiv 1904.09507",
        "not verified: the paper's table could not be read here; the research notes recorded it",
        values={"eth": (0.39, 0.64), "hotel": (0.39, 0.66), "univ": (0.55, 1.31),
                "zara1": (0.44, 0.64), "zara2": (0.51, 0.92)}),
    Published(
        "Trajectron++, corrected velocities", "agent",
        "leave-one-out on the same files; agents with >= 8 observed and 12 future steps per time "
        "step (our full windows); inputs recomputed without the future (the fix of its issue #40)",
        "StanfordASL/Trajectron-plus-plus issue #53 (a rerun of the eccv2020 branch with master's "
        "derivative_of; the maintainer called the values reasonable)",
        "read in the issue thread", values={"eth": (0.67, 1.18), "hotel": (0.18, 0.28),
                                            "univ": (0.30, 0.54),
                                            "zara1": (0.25, 0.41), "zara2": (0.18, 0.32)}),
    Published(
        "AgentFormer, after its normalisation fix", "agent",
        "leave-one-out with its own conversion of the same files; min over 20 samples per agent "
        "(eval.py)",
        "Khrylx/AgentFormer README (the numbers of the updated arXiv version)",
        "read in the repository", values={"eth": (0.45, 0.75), "hotel": (0.14, 0.22),
                                          "univ": (0.25, 0.45),
                                          "zara1": (0.18, 0.30), "zara2": (0.14, 0.24)}),
    Published(
        "Constant velocity, Schoeller et al. (OUR)", "agent",
        "counts partial tracks: agents present for at least 10 of the 20 steps, errors over the "
        "steps they have (ours: full windows only)",
        "cschoeller/constant_velocity_pedestrian_motion README at commit 0567bee "
        "(corrected values)",
        "read in the repository history", avg=(0.39, 0.83), ours=("socialways", "cv", "best_of_k"),
        k=1),
    Published(
        "Constant velocity, Schoeller et al. (OUR-S, K = 20)", "agent",
        "counts partial tracks (at least 10 of the 20 steps, errors over the steps they have); "
        "heading noise N(0, 25 deg) as our cv_k",
        "cschoeller/constant_velocity_pedestrian_motion README at commit 0567bee "
        "(corrected values)",
        "read in the repository history",
        avg=(0.28, 0.56), ours=("socialways", "cv_k", "best_of_k")),
)
