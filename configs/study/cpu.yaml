# The comparative study as the paper runs it, sized for a 2-core CPU (about
# 5 hours with two cells at once): all seven spaces on both tasks, the policy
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
overrides: [obs=image, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: {pick_place: 12, microwave: 6}
eval_every: 4
rollouts: 50
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
videos: 1
workers: 2                  # two cells at once, one thread each
