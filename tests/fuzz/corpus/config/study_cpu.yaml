# The comparative study sized for a 2-core CPU (about 4 hours): all seven
# spaces on both tasks with the privileged state observation (robot state in
# the space + object state; no images), so that training fits a CPU. The
# paper's image-based setting is configs/study/paper.yaml.
tasks: [pick_place, microwave]
spaces: [C, E_E, E_Q, E_AA, L_E, L_Q, L_AA]
demos: 100
collect_seed: 0
image_size: 96
preset: cpu
overrides: [obs=privileged, lr=1.0e-3, warmup_steps=500]
epochs: {pick_place: 20, microwave: 20}
eval_every: 10
rollouts: 50
eval_seed: 1000000
videos: 1
workers: 1
