#!/usr/bin/python3
"""The Python PyTorch reference for issue 4's speed comparison.

The same network (Chi et al.'s ConditionalUnet1D with FiLM; the cpu preset's
`flat` image encoder, the earlier `small` one, or none), the same squared-cosine DDPM loss, AdamW, an EMA update per
step, and Diffusion Policy's padded windows gathered from a lookat dataset held
in memory, trained end to end like `lookat train`. Prints one JSON line:
samples/s over the timed steps, after warm-up.

    /usr/bin/python3 bench/python_reference.py DATASET [--obs state|image] [--encoder flat|small] [--steps N]

`flat` (the cpu preset's: three ReLU convolutions, the map flattened into a
linear layer, no crop) is what `lookat train --preset cpu` trains; `small`
(four GroupNorm/Mish convolutions, average-pooled, random crop 0.9) is the
encoder of the first comparison, kept to repeat it.

Uses Debian's python3-torch (the same libtorch 1.13 as lookat) and python3-h5py.
"""
import argparse, json, math, time
import h5py, numpy as np, torch
import torch.nn as nn, torch.nn.functional as F


class Conv1dBlock(nn.Module):
    def __init__(s, i, o, k, g):
        super().__init__(); s.conv = nn.Conv1d(i, o, k, padding=k // 2); s.norm = nn.GroupNorm(g, o)
    def forward(s, x): return F.mish(s.norm(s.conv(x)))


class ResBlock(nn.Module):
    def __init__(s, i, o, cond, k, g):
        super().__init__(); s.b0 = Conv1dBlock(i, o, k, g); s.b1 = Conv1dBlock(o, o, k, g)
        s.film = nn.Linear(cond, 2 * o); s.o = o; s.res = nn.Conv1d(i, o, 1) if i != o else None
    def forward(s, x, c):
        h = s.b0(x); f = s.film(F.mish(c)).view(-1, 2, s.o, 1); h = f[:, 0] * h + f[:, 1]; h = s.b1(h)
        return h + (s.res(x) if s.res is not None else x)


class Unet(nn.Module):
    def __init__(s, adim, gcond, dims=(64, 128, 256), k=5, g=8, dsed=128):
        super().__init__(); s.dsed = dsed
        s.step = nn.Sequential(nn.Linear(dsed, 4 * dsed), nn.Mish(), nn.Linear(4 * dsed, dsed))
        cd = dsed + gcond; d = [adim] + list(dims); L = len(dims)
        s.down = nn.ModuleList(); s.ds = nn.ModuleList(); s.up = nn.ModuleList(); s.us = nn.ModuleList()
        for i in range(L):
            s.down.append(nn.ModuleList([ResBlock(d[i], d[i + 1], cd, k, g), ResBlock(d[i + 1], d[i + 1], cd, k, g)]))
            if i < L - 1: s.ds.append(nn.Conv1d(d[i + 1], d[i + 1], 3, 2, 1))
        s.mid = nn.ModuleList([ResBlock(d[-1], d[-1], cd, k, g), ResBlock(d[-1], d[-1], cd, k, g)])
        for i in range(L - 1, 0, -1):
            s.up.append(nn.ModuleList([ResBlock(2 * d[i + 1], d[i], cd, k, g), ResBlock(d[i], d[i], cd, k, g)]))
            s.us.append(nn.ConvTranspose1d(d[i], d[i], 4, 2, 1))
        s.final = nn.Sequential(Conv1dBlock(d[1], d[1], k, g), nn.Conv1d(d[1], adim, 1))
    def forward(s, x, t, gc):
        x = x.transpose(1, 2); half = s.dsed // 2
        fr = torch.exp(torch.arange(half) * -(math.log(10000) / (half - 1))); a = t.float()[:, None] * fr[None]
        c = torch.cat([s.step(torch.cat([a.sin(), a.cos()], 1)), gc], 1); skips = []
        for i, (r0, r1) in enumerate(s.down):
            x = r1(r0(x, c), c); skips.append(x)
            if i < len(s.ds): x = s.ds[i](x)
        x = s.mid[1](s.mid[0](x, c), c)
        for i, (r0, r1) in enumerate(s.up):
            x = torch.cat([x, skips[-1 - i]], 1); x = s.us[i](r1(r0(x, c), c))
        return s.final(x).transpose(1, 2)


def flat_encoder(height, width, feat=64):
    # As small_convnet() in src/policy/network.cpp: padding kernel/2, less 1 at stride 4.
    body = nn.Sequential(nn.Conv2d(3, 32, 8, 4, 3), nn.ReLU(), nn.Conv2d(32, 64, 4, 2, 2), nn.ReLU(),
                         nn.Conv2d(64, 64, 3, 1, 1), nn.ReLU(), nn.Flatten())
    with torch.no_grad(): inputs = body(torch.zeros(1, 3, height, width)).shape[1]
    return nn.Sequential(body, nn.Linear(inputs, feat))


def small_encoder(feat=64):
    layers, i = [], 3
    for w, k in [(16, 5), (32, 3), (64, 3), (128, 3)]:
        layers += [nn.Conv2d(i, w, k, 2, k // 2), nn.GroupNorm(8, w), nn.Mish()]; i = w
    return nn.Sequential(*layers, nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Linear(128, feat))


def main():
    p = argparse.ArgumentParser(); p.add_argument("dataset"); p.add_argument("--obs", default="image")
    p.add_argument("--encoder", choices=["flat", "small"], default="flat")
    p.add_argument("--steps", type=int, default=30); p.add_argument("--threads", type=int, default=2)
    p.add_argument("--batch", type=int, default=64); a = p.parse_args()
    torch.set_num_threads(a.threads); torch.manual_seed(0); rng = np.random.default_rng(0)
    n_obs, H, n_act = 2, 16, 8
    t0 = time.time()
    with h5py.File(a.dataset) as f:  # the whole dataset in memory, as lookat train holds it
        demos = sorted(f["data"].keys(), key=lambda k: int(k.split("_")[1]))
        qpos = [f["data"][d]["obs"]["qpos"][()].astype(np.float32) for d in demos]
        acts = [f["data"][d]["actions"][()].astype(np.float32) for d in demos]
        imgs = [f["data"][d]["obs"]["ego_rgb"][()] for d in demos] if a.obs == "image" else None
    load_s = time.time() - t0
    # The C-space arrays stand in for an encoded space (encoding is not what is compared).
    windows = [(e, s) for e, q in enumerate(qpos) for s in range(-(n_obs - 1), len(q) - H + n_act)]
    dim = qpos[0].shape[1]; feat = 64 if a.obs == "image" else 0
    crop = 0.9 if a.encoder == "small" else 1.0
    if a.obs != "image": enc = None
    elif a.encoder == "small": enc = small_encoder()
    else: enc = flat_encoder(*imgs[0].shape[1:3])
    unet = Unet(dim, (dim + feat) * n_obs)
    params = list(unet.parameters()) + (list(enc.parameters()) if enc else [])
    ema = [q.detach().clone() for q in params]
    opt = torch.optim.AdamW(params, lr=1e-4, weight_decay=1e-6)
    steps = torch.arange(101, dtype=torch.float64) / 100
    abar = torch.cos((steps + 0.008) / 1.008 * math.pi / 2) ** 2
    betas = torch.clamp(1 - abar[1:] / abar[:-1], max=0.999); alphas_cumprod = torch.cumprod(1 - betas, 0).float()

    def batch():
        pick = rng.integers(0, len(windows), a.batch); S, A, I = [], [], []
        for w in pick:
            e, s = windows[w]; T = len(qpos[e])
            rows = np.clip(np.arange(s, s + H), 0, T - 1)
            S.append(qpos[e][rows[:n_obs]]); A.append(acts[e][rows])
            if imgs is not None: I.append(imgs[e][rows[:n_obs]])
        S, A = torch.from_numpy(np.stack(S)), torch.from_numpy(np.stack(A))
        I = torch.from_numpy(np.stack(I)) if imgs is not None else None
        return S, A, I

    def train_step(it):
        S, A, I = batch(); B = A.shape[0]; cond = S
        if enc is not None:
            x = I.reshape(B * n_obs, *I.shape[2:]).permute(0, 3, 1, 2)
            if crop < 1:
                h, w = round(x.shape[2] * crop), round(x.shape[3] * crop)
                tops = np.random.randint(0, x.shape[2] - h + 1, B * n_obs); lefts = np.random.randint(0, x.shape[3] - w + 1, B * n_obs)
                x = torch.stack([x[i, :, t:t + h, l:l + w] for i, (t, l) in enumerate(zip(tops, lefts))])
            x = x.float() / 255
            cond = torch.cat([enc(x).view(B, n_obs, -1), S], 2)
        noise = torch.randn_like(A); t = torch.randint(0, 100, (B,)); ab = alphas_cumprod[t].view(B, 1, 1)
        loss = F.mse_loss(unet(ab.sqrt() * A + (1 - ab).sqrt() * noise, t, cond.reshape(B, -1)), noise)
        opt.zero_grad(); loss.backward(); opt.step()
        decay = min(0.9999, 1 - (1 + it) ** -0.75)
        with torch.no_grad():
            for e_, q in zip(ema, params): e_.mul_(decay).add_(q.detach(), alpha=1 - decay)

    for i in range(3): train_step(i)  # warm-up
    t0 = time.time()
    for i in range(a.steps): train_step(3 + i)
    sps = a.steps * a.batch / (time.time() - t0)
    print(json.dumps({"impl": "python-pytorch", "torch": torch.__version__, "obs": a.obs,
                      "encoder": a.encoder if enc else None, "batch": a.batch,
                      "threads": a.threads, "params": sum(q.numel() for q in params),
                      "train_samples_per_s": round(sps, 1), "dataset_load_s": round(load_s, 2)}))


if __name__ == "__main__":
    main()
