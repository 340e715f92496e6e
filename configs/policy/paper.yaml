# The paper's sizes (Chi et al. 2023 defaults): for a GPU workstation.
obs: image
n_obs_steps: 2
horizon: 16
n_action_steps: 8
frame_stride: 5             # one policy step = 5 control steps (10 Hz): a chunk spans 1.6 s
down_dims: [256, 512, 1024]
kernel_size: 5
n_groups: 8
diffusion_step_embed_dim: 256
encoder: resnet18
image_feature_dim: 512
crop_ratio: 0.875
num_train_timesteps: 100
clip_sample: true
inference: ddim
ddim_steps: 10
batch_size: 64
lr: 1.0e-4
weight_decay: 1.0e-6
warmup_steps: 500
epochs: 200
checkpoint_every: 10
ema_power: 0.75
ema_max_decay: 0.9999
seed: 0
device: cpu
threads: 2
