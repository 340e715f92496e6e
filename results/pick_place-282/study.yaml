tasks: [pick_place]
spaces: [L_E, E_E, C]
demos: 282
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: 36
eval_every: 4
rollouts: 50
eval_seed: 1000000
validation_rollouts: 50
validation_seed: 2000000
videos: 1
workers: 2
training_seeds: 1
seeded_spaces: []
viewpoint_ablation: true
ablations: []
