# lookat demo: both tasks in three spaces, sized to aim at 15 minutes on 2 cores (11 on an AVX-512
# CPU, 37 on an AVX2-only one: docs/benchmarks.md times it).
# Few demonstrations and a short training: the numbers show the pipeline, not
# the paper's result (run the cpu study for that). The policy sees the task
# through the moving camera as keypoints (obs=visible): image training does
# not fit in these minutes.
tasks: [pick_place, microwave]
spaces: [L_E, E_E, C]
demos: 30
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=visible, precision=fp32, lr=1.0e-3, warmup_steps=100]
# Timed at 18 min 18 s with 12 epochs each and an evaluation every 6 (on
# 2026-12-15): now one evaluation per cell, at its last epoch, with the
# viewpoint ablation beside it, and 10 epochs for pick_place.
epochs: {pick_place: 10, microwave: 12}
eval_every: 12
rollouts: 20
eval_seed: 1000000
videos: 1
workers: 2
