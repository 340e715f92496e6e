# The comparative study with the privileged state observation (robot state in
# the space + object state; no image), sized for a 2-core CPU (under 4 hours):
# all seven spaces on both tasks. The camera changes nothing the policy sees
# here: it is the upper bound beside the image study, configs/study/cpu.yaml.
tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
# The preset's U-Net (64/128/256): a 32/64/128 one trains 2.3x faster and did
# well in L_E, but its loss stalls at 0.125 in C (17-dim actions), which would
# bias the comparison.
overrides: [obs=privileged, precision=fp32, lr=1.0e-3, warmup_steps=500]
epochs: {pick_place: 40, microwave: 20}
eval_every: 10
rollouts: 50
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every checkpoint: they choose it, and the exported space
validation_seed: 2000000
videos: 1
workers: 2                  # two cells at once, one thread each: 1.45x the throughput of one cell on two
