#!/usr/bin/env python3
"""Writes yolov8n_random.onnx: the YOLOv8n network (architecture and size of Ultralytics' yolov8n at 640x640, as
its ONNX export looks after Conv+BatchNorm fusion) with seeded random weights, for latency measurements only.

  usage: make_yolov8n_model.py OUT.onnx [--size 640] [--classes 80] [--seed 8]

Input `images` [1, 3, S, S], output `output0` [1, 4 + C, (S/8)^2 + (S/16)^2 + (S/32)^2] = [1, 84, 8400] at 640:
cx, cy, w, h in input pixels, then C sigmoid class scores (the v8 layout of the onnx backend).

Network (width multiple 0.25, depth multiple 0.33):
  backbone  Conv 3x3/2 16, Conv 3x3/2 32, C2f 32 (1 bottleneck, shortcut), Conv 3x3/2 64, C2f 64 (2), Conv 3x3/2
            128, C2f 128 (2), Conv 3x3/2 256, C2f 256 (1), SPPF 256 (three chained 5x5 max pools)
  neck      upsample x2 + concat P4 -> C2f 128, upsample x2 + concat P3 -> C2f 64 (P3 out), Conv 3x3/2 + concat ->
            C2f 128 (P4 out), Conv 3x3/2 + concat -> C2f 256 (P5 out); neck C2f blocks have no shortcut
  head      per scale: box branch Conv 3x3 64, Conv 3x3 64, 1x1 to 4 x 16 (DFL bins); class branch Conv 3x3 80,
            Conv 3x3 80, 1x1 to C; DFL = softmax over the 16 bins and their expectation (1x1 conv with weights
            0..15), distances to boxes around the anchor points, times the stride
Every Conv is a convolution with bias followed by SiLU (Sigmoid then Mul, as the opset-12 export writes it).

The weights are random (fixed seed). While building, every node is also evaluated in numpy on a seeded smooth
random calibration image, and each convolution is scaled and shifted per output channel to zero mean and unit
variance there, which is what a BatchNorm folded into the convolution does in a real export; so activations stay
of order one through the 60+ convolutions (no overflow, no denormals). Class logits get mean -9 (about
Ultralytics' class prior) and std 1.5, so some hundreds of the 8400 anchors score above the 0.1 threshold, as
before NMS with a trained model. The boxes mean nothing; the cost per frame is real. --reference writes the numpy
output and the calibration image, to check that a runtime (OpenCV DNN) computes the same graph.
Prints parameter count and multiply-accumulates per frame. Needs only numpy and onnx (Debian's python3-onnx).
"""
import argparse
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 12  # what OpenCV 4.5/4.6's ONNX importer handles (Split with a `split` attribute, Resize with scales)
IR_VERSION = 7
REG_MAX = 16
# Class logits on the calibration image: mean -9 (about Ultralytics' class-bias prior for 80 classes at stride 8)
# and std 1.5, so a few hundred anchors pass the 0.1 threshold.
CLASS_LOGIT_BIAS = -9.0
CLASS_LOGIT_STD = 1.5


def conv2d(x, w, b, stride, pad):
    """Reference convolution (NCHW, batch 1) by im2col; used to calibrate the weights while building."""
    x = np.pad(x, ((0, 0), (0, 0), (pad, pad), (pad, pad)))
    cout, cin, k, _ = w.shape
    h = (x.shape[2] - k) // stride + 1
    wd = (x.shape[3] - k) // stride + 1
    cols = np.empty((cin, k, k, h, wd), np.float32)
    for i in range(k):
        for j in range(k):
            cols[:, i, j] = x[0, :, i:i + stride * h:stride, j:j + stride * wd:stride]
    y = w.reshape(cout, -1) @ cols.reshape(cin * k * k, -1)
    if b is not None:
        y += b[:, None]
    return y.reshape(1, cout, h, wd)


def max_pool5(x):
    padded = np.pad(x, ((0, 0), (0, 0), (2, 2), (2, 2)), constant_values=-np.inf)
    h, w = x.shape[2:]
    out = np.full_like(x, -np.inf)
    for i in range(5):
        for j in range(5):
            out = np.maximum(out, padded[:, :, i:i + h, j:j + w])
    return out


def sigmoid(x):
    return 1.0 / (1.0 + np.exp(-np.clip(x, -80.0, 80.0)))


class Builder:
    """Writes ONNX nodes and evaluates each one at once in numpy on a calibration image, so every convolution can
    be normalised as a fused BatchNorm would be (per output channel zero mean, unit variance before SiLU)."""

    def __init__(self, seed, size):
        self.rng = np.random.RandomState(seed)
        self.nodes = []
        self.inits = []
        self.params = 0
        self.macs = 0
        self.count = 0
        # Calibration input: smooth random image in [0, 1] (a blurred noise field), as a frame's pixel values.
        coarse = self.rng.uniform(0.0, 1.0, (1, 3, size // 32, size // 32)).astype(np.float32)
        image = coarse.repeat(32, axis=2).repeat(32, axis=3)
        image += self.rng.uniform(-0.1, 0.1, image.shape).astype(np.float32)
        self.values = {"images": np.clip(image, 0.0, 1.0)}

    def name(self, prefix):
        self.count += 1
        return f"{prefix}{self.count}"

    def const(self, array, prefix="c"):
        n = self.name(prefix)
        self.inits.append(numpy_helper.from_array(array, n))
        self.values[n] = array
        return n

    def node(self, op, inputs, prefix, value, **attrs):
        out = self.name(prefix)
        self.nodes.append(helper.make_node(op, inputs, [out], name=out, **attrs))
        self.values[out] = value.astype(np.float32)
        return out

    def conv(self, x, cin, cout, k, s, hw, act=True, out_std=1.0, out_bias=0.0):
        """Convolution with bias, optional SiLU; returns (tensor, output size). Random weights, then scaled and
        shifted per output channel so its output on the calibration image has mean out_bias, std out_std."""
        w = self.rng.standard_normal((cout, cin, k, k)).astype(np.float32)
        raw = conv2d(self.values[x], w, None, s, k // 2)
        mean = raw.mean(axis=(0, 2, 3))
        std = raw.std(axis=(0, 2, 3)) + 1e-6
        w *= (out_std / std)[:, None, None, None]
        b = (out_bias - mean * out_std / std).astype(np.float32)
        y_val = (raw - mean[None, :, None, None]) * (out_std / std)[None, :, None, None] + out_bias
        self.params += w.size + b.size
        out_hw = raw.shape[2]
        self.macs += cout * cin * k * k * out_hw * out_hw
        y = self.node("Conv", [x, self.const(w, "w"), self.const(b, "b")], "conv", y_val, kernel_shape=[k, k],
                      strides=[s, s], pads=[k // 2] * 4)
        if act:
            sig = self.node("Sigmoid", [y], "sig", sigmoid(y_val))
            y = self.node("Mul", [y, sig], "silu", y_val * self.values[sig])
        return y, out_hw

    def split(self, x, sizes, axis=1):
        outs = [self.name("split") for _ in sizes]
        self.nodes.append(helper.make_node("Split", [x], outs, name=outs[0] + "_op", axis=axis, split=list(sizes)))
        for out, value in zip(outs, np.split(self.values[x], np.cumsum(sizes)[:-1], axis=axis)):
            self.values[out] = value
        return outs

    def concat(self, xs, axis=1):
        return self.node("Concat", xs, "cat", np.concatenate([self.values[x] for x in xs], axis=axis), axis=axis)

    def binary(self, op, a, b_, prefix):
        va, vb = self.values[a], self.values[b_]
        value = {"Add": va + vb, "Sub": va - vb, "Mul": va * vb, "Div": va / vb}[op]
        return self.node(op, [a, b_], prefix, value)

    def reshape(self, x, shape, prefix):
        return self.node("Reshape", [x, self.const(np.array(shape, np.int64))], prefix,
                         self.values[x].reshape(shape))

    def c2f(self, x, cin, cout, n, shortcut, hw):
        c = cout // 2
        y, _ = self.conv(x, cin, 2 * c, 1, 1, hw)
        parts = self.split(y, [c, c])
        last = parts[-1]
        for _ in range(n):
            t, _ = self.conv(last, c, c, 3, 1, hw)
            t, _ = self.conv(t, c, c, 3, 1, hw)
            last = self.binary("Add", last, t, "res") if shortcut else t
            parts.append(last)
        y, _ = self.conv(self.concat(parts), (2 + n) * c, cout, 1, 1, hw)
        return y

    def sppf(self, x, cin, cout, hw):
        c = cin // 2
        y, _ = self.conv(x, cin, c, 1, 1, hw)
        pools = [y]
        for _ in range(3):
            pools.append(self.node("MaxPool", [pools[-1]], "pool", max_pool5(self.values[pools[-1]]),
                                   kernel_shape=[5, 5], strides=[1, 1], pads=[2] * 4))
        y, _ = self.conv(self.concat(pools), 4 * c, cout, 1, 1, hw)
        return y

    def upsample(self, x):
        roi = self.const(np.zeros(0, dtype=np.float32), "roi")
        scales = self.const(np.array([1, 1, 2, 2], dtype=np.float32), "scales")
        return self.node("Resize", [x, roi, scales], "up", self.values[x].repeat(2, axis=2).repeat(2, axis=3),
                         mode="nearest", coordinate_transformation_mode="asymmetric", nearest_mode="floor")


def build(size, classes, seed):
    if size % 32 != 0:
        raise ValueError(f"--size {size}: must be a multiple of 32")
    b = Builder(seed, size)
    hw = size
    x, hw = b.conv("images", 3, 16, 3, 2, hw)  # 320
    x, hw = b.conv(x, 16, 32, 3, 2, hw)  # 160
    x = b.c2f(x, 32, 32, 1, True, hw)
    x, hw = b.conv(x, 32, 64, 3, 2, hw)  # 80
    p3 = b.c2f(x, 64, 64, 2, True, hw)
    x, hw = b.conv(p3, 64, 128, 3, 2, hw)  # 40
    p4 = b.c2f(x, 128, 128, 2, True, hw)
    x, hw = b.conv(p4, 128, 256, 3, 2, hw)  # 20
    x = b.c2f(x, 256, 256, 1, True, hw)
    p5 = b.sppf(x, 256, 256, hw)
    s8, s16, s32 = size // 8, size // 16, size // 32

    n4 = b.c2f(b.concat([b.upsample(p5), p4]), 384, 128, 1, False, s16)
    out3 = b.c2f(b.concat([b.upsample(n4), p3]), 192, 64, 1, False, s8)
    d, _ = b.conv(out3, 64, 64, 3, 2, s8)
    out4 = b.c2f(b.concat([d, n4]), 192, 128, 1, False, s16)
    d, _ = b.conv(out4, 128, 128, 3, 2, s16)
    out5 = b.c2f(b.concat([d, p5]), 384, 256, 1, False, s32)

    box_ch = max(16, 64 // 4, REG_MAX * 4)
    cls_ch = max(64, min(classes, 100))
    levels = []
    anchor_xy, anchor_stride = [], []
    for feat, ch, fhw, stride in ((out3, 64, s8, 8), (out4, 128, s16, 16), (out5, 256, s32, 32)):
        t, _ = b.conv(feat, ch, box_ch, 3, 1, fhw)
        t, _ = b.conv(t, box_ch, box_ch, 3, 1, fhw)
        box, _ = b.conv(t, box_ch, 4 * REG_MAX, 1, 1, fhw, act=False)
        t, _ = b.conv(feat, ch, cls_ch, 3, 1, fhw)
        t, _ = b.conv(t, cls_ch, cls_ch, 3, 1, fhw)
        cls, _ = b.conv(t, cls_ch, classes, 1, 1, fhw, act=False, out_std=CLASS_LOGIT_STD,
                        out_bias=CLASS_LOGIT_BIAS)
        levels.append(b.reshape(b.concat([box, cls]), [1, 4 * REG_MAX + classes, fhw * fhw], "flat"))
        ys, xs = np.meshgrid(np.arange(fhw), np.arange(fhw), indexing="ij")
        anchor_xy.append(np.stack([xs.reshape(-1), ys.reshape(-1)]).astype(np.float32) + 0.5)
        anchor_stride.append(np.full(fhw * fhw, stride, dtype=np.float32))
    anchors = s8 * s8 + s16 * s16 + s32 * s32
    box, cls = b.split(b.concat(levels, axis=2), [4 * REG_MAX, classes])

    # DFL: [1, 64, A] -> [1, 4, 16, A] -> [1, 16, 4, A], softmax over the bins, expectation by a fixed 1x1 conv.
    box = b.reshape(box, [1, 4, REG_MAX, anchors], "dfl")
    box = b.node("Transpose", [box], "dfl", b.values[box].transpose(0, 2, 1, 3), perm=[0, 2, 1, 3])
    logits = b.values[box]
    e = np.exp(logits - logits.max(axis=1, keepdims=True))
    box = b.node("Softmax", [box], "dfl", e / e.sum(axis=1, keepdims=True), axis=1)
    bins = np.arange(REG_MAX, dtype=np.float32).reshape(1, REG_MAX, 1, 1)
    box = b.node("Conv", [box, b.const(bins, "bins")], "dfl", conv2d(b.values[box], bins, None, 1, 0),
                 kernel_shape=[1, 1])
    lt, rb = b.split(b.reshape(box, [1, 4, anchors], "dist"), [2, 2])
    anchor_points = b.const(np.concatenate(anchor_xy, axis=1).reshape(1, 2, anchors), "anchors")
    x1y1 = b.binary("Sub", anchor_points, lt, "x1y1")
    x2y2 = b.binary("Add", anchor_points, rb, "x2y2")
    centre = b.binary("Div", b.binary("Add", x1y1, x2y2, "sum"), b.const(np.array(2.0, np.float32)), "cxy")
    wh = b.binary("Sub", x2y2, x1y1, "wh")
    # Full [1, 4, A] rather than a broadcast [1, 1, A]: OpenCV 4.6 cannot broadcast a constant over channels here.
    strides = b.const(np.tile(np.concatenate(anchor_stride).reshape(1, 1, anchors), (1, 4, 1)), "strides")
    dbox = b.binary("Mul", b.concat([centre, wh]), strides, "dbox")
    scores = b.node("Sigmoid", [cls], "scores", sigmoid(b.values[cls]))
    b.nodes.append(helper.make_node("Concat", [dbox, scores], ["output0"], name="output0", axis=1))
    output = np.concatenate([b.values[dbox], b.values[scores]], axis=1)

    graph = helper.make_graph(
        b.nodes, "yolov8n_random",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 4 + classes, anchors])], b.inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)])
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    return model, b.params, b.macs, output, b.values["images"]


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out")
    parser.add_argument("--size", type=int, default=640)
    parser.add_argument("--classes", type=int, default=80)
    parser.add_argument("--seed", type=int, default=8)
    parser.add_argument("--reference", metavar="OUT.f32",
                        help="also write the numpy output on the calibration image (raw float32) and the image "
                             "itself to OUT.f32.input, to check a runtime against")
    args = parser.parse_args(argv[1:])
    try:
        model, params, macs, output, model_input = build(args.size, args.classes, args.seed)
    except ValueError as e:
        print(f"make_yolov8n_model.py: {e}", file=sys.stderr)
        return 2
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    onnx.save(model, args.out)
    if args.reference:
        output.astype(np.float32).tofile(args.reference)
        model_input.astype(np.float32).tofile(args.reference + ".input")
    print(f"{args.out}: YOLOv8n architecture, random weights (seed {args.seed}), input {args.size}x{args.size}, "
          f"{params / 1e6:.2f} M parameters, {macs / 1e9:.2f} GMAC ({2 * macs / 1e9:.1f} GFLOPs) per frame")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
