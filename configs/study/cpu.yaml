# The comparative study as the paper runs it, sized for a 2-core CPU: all
# seven spaces on both tasks, the policy
# seeing the ego camera's image and the robot state in its space, nothing
# else. Training is counted in gradient steps (an epoch is 1000 steps of
# batch 64), the same for every space. The privileged-state upper bound is
# configs/study/cpu-privileged.yaml.
tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
# precision is pinned so that a study resumed on a CPU with other features
# trains every cell alike (bf16 passed one cell's check: docs/policy.md).
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: {pick_place: 12, microwave: 6}
eval_every: 4
rollouts: 50
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
# The cells the paper's claims rest on are trained three times (policy seeds
# 0, 1, 2); Table I gives the mean and range over the runs.
training_seeds: 3
seeded_spaces: [L_E, E_E, C, best]
videos: 1
workers: 2                  # two cells at once, one thread each
# Besides the held camera, each cell's chosen checkpoint is evaluated with a
# black image, with another rollout's image, and with the camera driven by the
# expert's viewpoint rule (docs/study.md), on the test seeds.
ablations: [black_image, other_image, expert_viewpoint]
