# lookat demo: both tasks in three spaces, sized to aim at 15 minutes on 2 cores
# (docs/benchmarks.md logs its time on each CPU it ran on).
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
# One evaluation per cell, at its last epoch, with the viewpoint ablation
# beside it.
epochs: {pick_place: 10, microwave: 12}
eval_every: 12
rollouts: 20
eval_seed: 1000000
videos: 1
workers: 2
