#!/usr/bin/env python3
"""Writes a small TF.js graph model in the shape of the onnx-tf export NanoDet ships as (NCHW tensors wrapped
in NHWC transposes), converts it with services/detect/models/tfjs_to_onnx.py, and writes a numpy reference of
its outputs, for the converter's unit test (tfjs_convert_test.cpp) on machines without npm or network.

    make_tfjs_fixture.py CONVERTER OUT_DIR

OUT_DIR gets tfjs/model.json + group1-shard1of1.bin, converted.onnx, input.f32 (NCHW [1, 2, 6, 6]) and
expected_scores.f32 ([1, 9, 1]) / expected_dists.f32 ([1, 9, 2]), and the graph covers Pad, Transpose, Conv2D
(NHWC, VALID, float16 weights, stride 2), bias Add, LeakyRelu, PadV2 with -inf + MaxPool, ConcatV2, SplitV,
Sigmoid, Reshape with a folded SparseToDense shape, and explicitly named outputs.
"""

import json
import os
import subprocess
import sys

import numpy as np


def const(name, array, dtype):
    return {"name": name, "op": "Const", "attr": {"dtype": {"type": dtype}, "value": {"tensor": {}}}}, array


def conv_nhwc(x, w, stride):
    n, h, wd, cin = x.shape
    kh, kw, _, cout = w.shape
    oh, ow = (h - kh) // stride + 1, (wd - kw) // stride + 1
    out = np.zeros((n, oh, ow, cout), np.float64)
    for i in range(oh):
        for j in range(ow):
            patch = x[:, i * stride:i * stride + kh, j * stride:j * stride + kw, :]
            out[:, i, j, :] = np.tensordot(patch, w, axes=([1, 2, 3], [0, 1, 2]))
    return out


def maxpool_nchw(x, k, s):
    n, c, h, w = x.shape
    oh, ow = (h - k) // s + 1, (w - k) // s + 1
    out = np.zeros((n, c, oh, ow))
    for i in range(oh):
        for j in range(ow):
            out[:, :, i, j] = x[:, :, i * s:i * s + k, j * s:j * s + k].max(axis=(2, 3))
    return out


def main():
    converter, out = sys.argv[1], sys.argv[2]
    rng = np.random.default_rng(7)
    os.makedirs(os.path.join(out, "tfjs"), exist_ok=True)
    w = rng.normal(0, 0.5, (3, 3, 2, 3)).astype(np.float16).astype(np.float32)  # HWIO, stored as float16
    bias = rng.normal(0, 0.2, (3,)).astype(np.float16).astype(np.float32)
    nodes, weights = [], []

    def add_const(name, array, dtype, quant=False):
        node, arr = const(name, array, dtype)
        nodes.append(node)
        weights.append((name, arr, quant))

    add_const("pads", np.array([[0, 0], [0, 0], [1, 1], [1, 1]], np.int32), "DT_INT32")
    add_const("to_nhwc", np.array([0, 2, 3, 1], np.int32), "DT_INT32")
    add_const("to_nchw", np.array([0, 3, 1, 2], np.int32), "DT_INT32")
    add_const("kernel", w, "DT_FLOAT", True)
    add_const("bias", bias, "DT_FLOAT", True)
    add_const("pool_pads", np.array([[0, 0], [0, 0], [1, 1], [1, 1]], np.int32), "DT_INT32")
    add_const("neg_inf", np.array(-np.inf, np.float32), "DT_FLOAT")
    add_const("concat_axis", np.array(1, np.int32), "DT_INT32")
    add_const("split_sizes", np.array([1, 2], np.int32), "DT_INT32")
    add_const("split_dim", np.array(1, np.int32), "DT_INT32")
    add_const("shape_s", np.array([1, 1, -1], np.int32), "DT_INT32")
    add_const("shape_d", np.array([1, 2, -1], np.int32), "DT_INT32")
    add_const("where", np.zeros((0, 1), np.int32), "DT_INT32")
    add_const("dense_shape", np.array([3], np.int32), "DT_INT32")
    add_const("dense_values", np.zeros((0,), np.int32), "DT_INT32")
    add_const("zero", np.array(0, np.int32), "DT_INT32")
    add_const("swap", np.array([0, 2, 1], np.int32), "DT_INT32")

    def op(name, kind, inputs, **attr):
        nodes.append({"name": name, "op": kind, "input": inputs, "attr": attr})

    op("x", "Placeholder", [], shape={"shape": {"dim": [{"size": "1"}, {"size": "2"}, {"size": "6"}, {"size": "6"}]}})
    op("pad", "Pad", ["x", "pads"])
    op("nhwc", "Transpose", ["pad", "to_nhwc"])
    op("conv", "Conv2D", ["nhwc", "kernel"], padding={"s": "VkFMSUQ="}, data_format={"s": "TkhXQw=="},
       strides={"list": {"i": ["1", "2", "2", "1"]}}, dilations={"list": {"i": ["1", "1", "1", "1"]}})
    op("biased", "Add", ["conv", "bias"])
    op("nchw", "Transpose", ["biased", "to_nchw"])
    op("act", "LeakyRelu", ["nchw"], alpha={"f": 0.1})
    op("pool_pad", "PadV2", ["act", "pool_pads", "neg_inf"])
    op("pool_nhwc", "Transpose", ["pool_pad", "to_nhwc"])
    op("pool", "MaxPool", ["pool_nhwc"], padding={"s": "VkFMSUQ="}, data_format={"s": "TkhXQw=="},
       ksize={"list": {"i": ["1", "3", "3", "1"]}}, strides={"list": {"i": ["1", "1", "1", "1"]}})
    op("pool_nchw", "Transpose", ["pool", "to_nchw"])
    op("cat", "ConcatV2", ["act", "pool_nchw", "concat_axis"], N={"i": "2"})
    op("sliced", "SplitV", ["cat", "split_sizes", "split_dim"], num_split={"i": "2"})
    # A SparseToDense of nothing added to the reshape shape, as onnx-tf writes it (folded by the converter).
    op("dense", "SparseToDense", ["where", "dense_shape", "dense_values", "zero"])
    op("shape_s2", "AddV2", ["shape_s", "dense"])
    op("sig", "Sigmoid", ["sliced"])
    op("flat_s", "Reshape", ["sig", "shape_s2"])
    op("flat_d", "Reshape", ["sliced:1", "shape_d"])
    op("scores_t", "Transpose", ["flat_s", "swap"])
    op("dists_t", "Transpose", ["flat_d", "swap"])
    op("Identity", "Identity", ["dists_t"])
    op("Identity_1", "Identity", ["scores_t"])

    blob = b""
    specs = []
    for name, arr, quant in weights:
        spec = {"name": name, "shape": list(arr.shape), "dtype": "float32" if arr.dtype == np.float32 else "int32"}
        if quant:
            spec["quantization"] = {"dtype": "float16", "original_dtype": "float32"}
            blob += arr.astype(np.float16).tobytes()
        else:
            blob += arr.astype(np.float32 if arr.dtype == np.float32 else np.int32).tobytes()
        specs.append(spec)
    model = {"format": "graph-model", "generatedBy": "usvt test", "convertedBy": "usvt test",
             "modelTopology": {"node": nodes}, "weightsManifest": [{"paths": ["group1-shard1of1.bin"], "weights": specs}]}
    with open(os.path.join(out, "tfjs", "model.json"), "w") as f:
        json.dump(model, f)
    with open(os.path.join(out, "tfjs", "group1-shard1of1.bin"), "wb") as f:
        f.write(blob)

    x = rng.normal(0, 1, (1, 2, 6, 6)).astype(np.float32)
    padded = np.pad(x, ((0, 0), (0, 0), (1, 1), (1, 1)))
    y = conv_nhwc(padded.transpose(0, 2, 3, 1).astype(np.float64), w.astype(np.float64), 2) + bias
    act = np.where(y > 0, y, 0.1 * y).transpose(0, 3, 1, 2)  # NCHW [1, 3, 3, 3]
    pool = maxpool_nchw(np.pad(act, ((0, 0), (0, 0), (1, 1), (1, 1)), constant_values=-np.inf), 3, 1)
    cat = np.concatenate([act, pool], axis=1)  # [1, 6, 3, 3]
    scores = (1.0 / (1.0 + np.exp(-cat[:, :1]))).reshape(1, 1, -1).transpose(0, 2, 1)
    dists = cat[:, 1:3].reshape(1, 2, -1).transpose(0, 2, 1)
    x.tofile(os.path.join(out, "input.f32"))
    scores.astype(np.float32).tofile(os.path.join(out, "expected_scores.f32"))
    dists.astype(np.float32).tofile(os.path.join(out, "expected_dists.f32"))
    subprocess.run([sys.executable, converter, os.path.join(out, "tfjs", "model.json"),
                    os.path.join(out, "converted.onnx"), "--output", "scores=Identity_1", "--output",
                    "dists=Identity"], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
