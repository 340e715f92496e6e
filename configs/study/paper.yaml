# The paper's study (§V) for a GPU workstation: ego images, the paper's policy
# sizes (ResNet-18 with GroupNorm, U-Net 256/512/1024), 200 epochs for
# pick-and-place and 10 for the microwave, the paper's demonstration counts
# (282 pick-and-place, 151 microwave), 100 rollouts per evaluation.
tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: {pick_place: 282, microwave: 151}
collect_seed: 0
image_size: 96
preset: paper
overrides: [device=cuda]
epochs: {pick_place: 200, microwave: 10}
eval_every: 50
rollouts: 100
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 100    # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
videos: 2
workers: 1
ablations: [black_image, other_image, expert_viewpoint]
