format: tryon-batch-manifest
version: 1
name: seed
bodies:
  - id: default
  - id: tall
    parameters: {height: 1.92, shoulder_width: 0.42, arm_length: 0.6, leg_length: 0.93}
  - id: grid
    grid:
      chest_girth: [0.9, 1.1]
garments:
  - {id: shirt, type: shirt}
motions:
  - {id: step, file: step.bvh, first: 0, last: 12, step: 2}
pipeline:
  executor: rest_pose
