# Sized for a 2-core CPU: a small U-Net and a small image encoder.
# Any key can be overridden on the command line: lookat train ... horizon=16
obs: image                  # image (ego RGB + robot state) | state (robot + object state, no image)
n_obs_steps: 2
horizon: 16
n_action_steps: 8
frame_stride: 5             # one policy step = 5 control steps (10 Hz): a chunk spans 1.6 s
down_dims: [64, 128, 256]
kernel_size: 5
n_groups: 8
diffusion_step_embed_dim: 128
encoder: flat               # small (keypoints) | flat (flattened map) | resnet18
image_feature_dim: 64       # small and flat encoders' output (resnet18: 512)
crop_ratio: 1.0             # random crop in training, centre crop in evaluation; none: see docs/policy.md "Presets"
num_train_timesteps: 100
clip_sample: true
inference: ddim             # ddim | ddpm
ddim_steps: 10
batch_size: 64
lr: 1.0e-4
weight_decay: 1.0e-6
warmup_steps: 200
epochs: 60
checkpoint_every: 10
ema_power: 0.75
ema_max_decay: 0.9999
seed: 0
device: cpu
threads: 2
precision: auto             # bf16 image convolutions on a CPU with AVX512_BF16 or AMX-BF16, else fp32 | fp32 | bf16
