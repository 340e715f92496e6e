tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
cells:
  - {task: pick_place, space: E_E, camera: ego, rotation_frame: world}
  - {task: pick_place, space: E_E, camera: ego}
  - {task: pick_place, space: L_E, camera: ego}
  - {task: microwave, space: E_E, camera: ego, rotation_frame: world}
  - {task: microwave, space: E_E, camera: ego}
  - {task: microwave, space: L_E, camera: ego}
  - {task: pick_place, space: E_Q, camera: ego, rotation_frame: world}
  - {task: pick_place, space: E_AA, camera: ego, rotation_frame: world}
  - {task: microwave, space: E_Q, camera: ego, rotation_frame: world}
  - {task: microwave, space: E_AA, camera: ego, rotation_frame: world}
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: {microwave: 6, pick_place: 12}
eval_every: 4
rollouts: 100
eval_seed: 5000000
validation_rollouts: 50
validation_seed: 2000000
videos: 1
workers: 2
training_seeds: 3
seeded_spaces: [E_E, L_E]
viewpoint_ablation: false
ablations: []
run_order: cell_by_cell
