#!/usr/bin/env python3
"""Writes the hard-pose test motions (issue 18) beside this script: the
skeleton of arms_down.bvh (a T-pose, y up, z forward), 13 frames that ramp
from the rest pose to the target pose.

  sit.bvh           hips flexed 110 degrees, knees 100, spine bent forward:
                    thighs against the belly
  crossed_legs.bvh  thighs adducted across each other, one a little forward
  kneel.bvh         knees flexed 150 degrees, thighs nearly upright: the
                    calves against the thighs, as when kneeling

Channels per joint Z X Y (degrees); X flexes forward (a negative hip X
brings the thigh forward), Z abducts (a negative LeftArm Z lowers the arm).
Run: python3 data/examples/make_pose_bvh.py"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
JOINTS = ["Spine", "Spine1", "Neck", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm", "RightForeArm",
          "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "RightUpLeg", "RightLeg", "RightFoot"]
POSES = {
    "sit.bvh": {"Spine": (0, 20, 0), "Spine1": (0, 20, 0), "LeftArm": (-45, 0, 0), "RightArm": (45, 0, 0),
                "LeftUpLeg": (0, -110, 0), "RightUpLeg": (0, -110, 0), "LeftLeg": (0, 100, 0),
                "RightLeg": (0, 100, 0)},
    "crossed_legs.bvh": {"LeftArm": (-45, 0, 0), "RightArm": (45, 0, 0), "LeftUpLeg": (-25, -20, 0),
                         "RightUpLeg": (22, 0, 0)},
    "kneel.bvh": {"LeftArm": (-45, 0, 0), "RightArm": (45, 0, 0), "LeftUpLeg": (0, -10, 0), "RightUpLeg": (0, -10, 0),
                  "LeftLeg": (0, 150, 0), "RightLeg": (0, 150, 0)},
}
FRAMES = 13


def hierarchy():
    text = open(os.path.join(HERE, "arms_down.bvh")).read()
    return text[: text.index("MOTION")]


def main():
    head = hierarchy()
    for name, target in POSES.items():
        rows = []
        for f in range(FRAMES):
            t = f / (FRAMES - 1)
            values = [0.0, 92.0, 0.0, 0.0, 0.0, 0.0]
            for j in JOINTS:
                z, x, y = target.get(j, (0, 0, 0))
                values += [t * z, t * x, t * y]
            rows.append(" ".join(f"{v:.4f}" for v in values))
        with open(os.path.join(HERE, name), "w") as out:
            out.write(head + f"MOTION\nFrames: {FRAMES}\nFrame Time: 0.04\n" + "\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
