#!/usr/bin/env python3
"""Collects a tiny dataset with the real lookat binary, converts it to a zarr
store and reads that with Python's zarr as diffusion_policy's ReplayBuffer
does, comparing it with h5py's view of the dataset; then converts the store
back and checks the new dataset is the old one, byte for byte.
Usage: zarr_round_trip.py LOOKAT_BINARY"""
import json
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import zarr

lookat = sys.argv[1]


def run(*args, ok=True):
    r = subprocess.run([lookat, *args], capture_output=True, text=True)
    if ok and r.returncode != 0:
        raise SystemExit(f"lookat {' '.join(args)} failed: {r.stderr}")
    return r


with tempfile.TemporaryDirectory() as tmp:
    h5 = f"{tmp}/tiny.h5"
    store = f"{tmp}/tiny.zarr"
    back = f"{tmp}/back.h5"
    run("collect", "--task", "microwave", "--episodes", "3", "--seed", "7", "--image", "24x16", "--out", h5)
    run("convert", h5, "--to", "zarr", "--space", "E_Q", "--out", store)
    root = zarr.open(store, mode="r")
    with h5py.File(h5, "r") as f:
        data = f["data"]
        demos = [data[f"demo_{i}"] for i in range(3)]
        lengths = [d.attrs["num_samples"] for d in demos]
        assert list(root["meta/episode_ends"][:]) == list(np.cumsum(lengths)), root["meta/episode_ends"][:]
        for name, field in (("qpos", "obs/qpos"), ("action", "actions"), ("object", "obs/object"),
                            ("visible", "obs/visible"), ("img", "obs/ego_rgb")):
            expected = np.concatenate([d[field][:] for d in demos])
            got = root[f"data/{name}"][:]
            assert got.dtype == expected.dtype, (name, got.dtype, expected.dtype)
            assert np.array_equal(got, expected), name
        assert root["data/img"].chunks == (1, 16, 24, 3), root["data/img"].chunks
        assert root["data/img"].compressor.codec_id == "blosc"
        # E_Q: the gripper and the camera, each a position and a quaternion, and the width
        assert root["data/state"].shape == (sum(lengths), 15), root["data/state"].shape
        assert root.attrs["task"] == "microwave"
        assert root.attrs["state_space"] == "E_Q"
        assert root.attrs["seeds"] == [int(d.attrs["seed"]) for d in demos], root.attrs["seeds"]
        assert root.attrs["object_labels"] == json.loads(data.attrs["object_labels"])
    run("convert", store, "--to", "hdf5", "--out", back)
    with open(h5, "rb") as a, open(back, "rb") as b:
        assert a.read() == b.read(), "the dataset read back differs from the original"
    # Nothing is overwritten without --force, and a folder that is not a store is named.
    r = run("convert", store, "--to", "hdf5", "--out", back, ok=False)
    assert r.returncode != 0 and "already exists; pass --force" in r.stderr, r.stderr
    r = run("convert", tmp, "--to", "hdf5", "--out", f"{tmp}/x.h5", ok=False)
    assert r.returncode != 0 and "is not a zarr store of lookat convert" in r.stderr, r.stderr
    r = run("convert", h5, "--to", "parquet", "--out", f"{tmp}/x", ok=False)
    assert r.returncode != 0 and "--to must be zarr or hdf5" in r.stderr, r.stderr
print("zarr reads the store, and the store converts back to the same dataset")
