#!/usr/bin/env python3
"""Collects a tiny dataset with the real lookat binary and reads it with h5py,
as a robomimic user would. Usage: h5py_reads_dataset.py LOOKAT_BINARY"""
import json
import subprocess
import sys
import tempfile

import h5py

lookat = sys.argv[1]
with tempfile.TemporaryDirectory() as tmp:
    out = f"{tmp}/tiny.h5"
    subprocess.run([lookat, "collect", "--task", "microwave", "--episodes", "2", "--seed", "5",
                    "--image", "32x24", "--out", out], check=True, capture_output=True)
    with h5py.File(out, "r") as f:
        data = f["data"]
        assert data.attrs["format"] == "lookat-dataset-2", data.attrs["format"]
        assert json.loads(data.attrs["visible_labels"])[:4] == [
            "handle.centre.u", "handle.centre.v", "handle.centre.depth", "handle.centre.visible"]
        assert data.attrs["task"] == "microwave"
        assert data.attrs["num_demos"] == 2
        assert sorted(data.keys()) == ["demo_0", "demo_1"], list(data.keys())
        total = 0
        for name in ("demo_0", "demo_1"):
            demo = data[name]
            T = demo.attrs["num_samples"]
            total += T
            assert demo["obs/ego_rgb"].shape == (T, 24, 32, 3), demo["obs/ego_rgb"].shape
            assert demo["obs/ego_rgb"].dtype == "uint8"
            assert demo["obs/ego_rgb"].chunks == (1, 24, 32, 3)
            assert demo["obs/qpos"].shape == (T, 17)
            assert demo["actions"].shape == (T, 17)
            assert demo["obs/object"].shape == (T, 8)
            assert demo["obs/visible"].shape == (T, 24), demo["obs/visible"].shape  # 6 keypoints x 4
            assert demo.attrs["success"] == 1
            assert demo["obs/ego_rgb"][0].std() > 1.0, "blank first image"
        assert data.attrs["total"] == total
print("h5py reads the dataset")
