# The comparative study with the visible observation: the robot state in the
# space and, for each task keypoint, where the ego camera sees it (image
# position, depth, a flag; zeros while it is out of view or hidden). As cheap
# to train as the privileged state, yet the policy knows where an object is
# only while it looks at it. Sized like cpu-privileged.yaml.
tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=visible, precision=fp32, lr=1.0e-3, warmup_steps=500]
epochs: {pick_place: 40, microwave: 20}
eval_every: 10
rollouts: 50
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
videos: 1
workers: 2                  # two cells at once, one thread each
