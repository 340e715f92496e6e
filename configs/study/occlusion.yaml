# Does moving the camera help where the viewpoint decides? occluded_pick
# (the cube and goal behind a screen) with the policy seeing through its
# camera's image: the viewpoint arm's camera moved by the policy (L_E, E_E)
# against fixed cameras with the viewpoint arm parked, trained in the
# manipulation-only space M_E (the gripper's pose and width): the overview in
# front of the table, a camera straight above it, and one on the gripper's
# wrist. Each camera gets its own demonstrations (the expert keeps the
# viewpoint arm parked for the fixed ones). Sized like the cpu study.
tasks: [occluded_pick]
cells:
  - {task: occluded_pick, space: L_E, camera: ego}
  - {task: occluded_pick, space: E_E, camera: ego}
  - {task: occluded_pick, space: M_E, camera: static:overview}
  - {task: occluded_pick, space: M_E, camera: static:top}
  - {task: occluded_pick, space: M_E, camera: wrist}
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: 12
eval_every: 4
rollouts: 50
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
videos: 1
workers: 2                  # two cells at once, one thread each
# Besides the held camera, the ego cells' chosen checkpoints are evaluated
# with a black image, another rollout's image and the expert's viewpoint.
ablations: [black_image, other_image, expert_viewpoint]
