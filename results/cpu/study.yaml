tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: {microwave: 6, pick_place: 12}
eval_every: 4
rollouts: 50
eval_seed: 1000000
validation_rollouts: 50
validation_seed: 2000000
videos: 1
workers: 2
training_seeds: 3
seeded_spaces: [L_E, E_E, C, best]
viewpoint_ablation: true
ablations: [black_image, other_image, expert_viewpoint]
