# For tests: seconds, not minutes.
obs: state
n_obs_steps: 2
horizon: 8
n_action_steps: 4
frame_stride: 2
down_dims: [16, 32]
kernel_size: 3
n_groups: 4
diffusion_step_embed_dim: 16
encoder: small
image_feature_dim: 16
crop_ratio: 0.9
num_train_timesteps: 100
clip_sample: true
inference: ddim
ddim_steps: 10
batch_size: 32
lr: 1.0e-3
weight_decay: 1.0e-6
warmup_steps: 10
epochs: 5
checkpoint_every: 2
ema_power: 0.75
ema_max_decay: 0.9999
seed: 0
device: cpu
threads: 1
