"""Motion capture: BVH files as our reader reads them (docs/motion.md).

    m = tryon.motion.read_bvh("01_01.bvh")
    m.joint_names, m.parents, m.offsets (#joints x 3, file units), m.channels,
    m.frame_time (s), m.num_frames, m.values (#frames x #channels, degrees and file units)
"""
from ._tryon import BvhMotion, read_bvh  # noqa: F401

__all__ = ["BvhMotion", "read_bvh"]
