# Does the camera rotation's wrap make look-at win? The end-effector spaces'
# camera rotation, given in the world frame (the first cpu study's frame),
# sits at every representation's wrap (the arms face each other: a yaw near
# pi); in each arm's mount frame (the default since) it does not. E_E in both
# frames beside L_E (which carries no camera rotation), three training runs
# each, on the cpu study's data, recipe and validation seeds, tested on 100
# seeds no committed study has used. The cells run in the listed order, each
# cell's three runs together, so that a study stopped early has whole cells:
# pick_place (the causal test), then the microwave, then E_Q and E_AA in the
# world frame once each (their arm-mount cells are results/cpu's). The
# ablations are left out: this study asks about the frame, not the camera.
# Run: `lookat study --config rotation-frame --out DIR` (about 25 hours of
# machine time on 2 cores, two cells at once on one thread each); the light
# outputs go to results/rotation-frame.
tasks: [pick_place, microwave]
cells:
  - {task: pick_place, space: E_E, rotation_frame: world}
  - {task: pick_place, space: E_E}
  - {task: pick_place, space: L_E}
  - {task: microwave, space: E_E, rotation_frame: world}
  - {task: microwave, space: E_E}
  - {task: microwave, space: L_E}
  - {task: pick_place, space: E_Q, rotation_frame: world}
  - {task: pick_place, space: E_AA, rotation_frame: world}
  - {task: microwave, space: E_Q, rotation_frame: world}
  - {task: microwave, space: E_AA, rotation_frame: world}
run_order: cell_by_cell
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=image, precision=fp32, lr=1.0e-3, warmup_steps=500, steps_per_epoch=1000]
epochs: {pick_place: 12, microwave: 6}
eval_every: 4
rollouts: 100
eval_seed: 5000000          # the test seeds: no committed study has used them
validation_rollouts: 50     # every checkpoint: they choose it
validation_seed: 2000000
training_seeds: 3
seeded_spaces: [E_E, L_E]
videos: 1
workers: 2                  # two cells at once, one thread each
viewpoint_ablation: false
