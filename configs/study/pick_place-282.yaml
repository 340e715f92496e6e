# Pick-and-place toward the paper's training budget: the paper's 282
# demonstrations, and L_E, E_E and C trained for 36 000 gradient steps of
# batch 64 each (3x the cpu study's 12 000; the paper's 200 epochs are about
# 340 000), with the validation curve every 4 000 steps. Does the gap to the
# paper's 0.92 / 0.84 / 0.00 close with data and steps? The same policy
# settings as the cpu study, so its pick_place cells are the 100-demonstration,
# 12 000-step point of the same curve. Run: results/pick_place-282 (about
# 4.5 hours on a 2-core AVX-512 AMD EPYC, two cells at once on one thread
# each; expect about 16 on 2 AVX2 cores, where bench policy gives 0.62 s a
# one-thread step).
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
eval_seed: 1000000          # the test seeds: each cell's chosen checkpoint, once
validation_rollouts: 50     # every 4 000 steps: they choose each cell's checkpoint
validation_seed: 2000000
videos: 1
workers: 2                  # two cells at once, one thread each
