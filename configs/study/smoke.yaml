# Minutes, for tests: one task, two spaces, a tiny policy, a few rollouts.
tasks: [pick_place]
spaces: [L_E, C]
demos: 2
collect_seed: 0
image_size: 32
preset: tiny
overrides: [obs=privileged]
epochs: 2
eval_every: 2
rollouts: 2
eval_seed: 1000000
validation_rollouts: 2
validation_seed: 2000000
videos: 0
workers: 1
