# lookat demo: both tasks in three spaces, sized for about 15 minutes on 2 cores.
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
overrides: [obs=visible, lr=1.0e-3, warmup_steps=100]
epochs: {pick_place: 12, microwave: 12}
eval_every: 6
rollouts: 20
eval_seed: 1000000
videos: 1
workers: 2
