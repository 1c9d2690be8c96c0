#!/usr/bin/env python3
"""Writes the ONNX models of the detect tests and benchmarks into OUT_DIR (default: current directory).

  tiny_v8.onnx    input [1,3,64,64] -> output [1, 4+C, N] (YOLOv8/v9/v11 layout), C=4, N=7
  tiny_v5.onnx    input [1,3,64,64] -> output [1, N, 5+C] (YOLOv5 layout), same boxes
  bad_shape.onnx  input [1,3,64,64] -> output [1, 2, 3] (no YOLO layout)
  yolo_sized.onnx input [1,3,640,640] -> output [1, 84, 8400]: a YOLOv8n-sized convolutional network with fixed
                  pseudo-random weights, for latency only (its boxes mean nothing); written only with --yolo-sized

The tiny models are GlobalAveragePool -> 1x1 Conv -> Reshape. The Conv weights are zero except one, so the output
is the Conv bias (the table BOXES below) plus 0.5 x mean(input channel 0) on box 6's class-2 score: tests use
that score to check channel order and normalisation. OpenCV 4.6's ONNX importer needs kernel_shape on Conv;
opset 12 and IR version 7 are what it was checked with.
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

OPSET = 12
IR_VERSION = 7
INPUT = 64
NUM_CLASSES = 4

# (cx, cy, w, h) in network-input pixels, objectness (v5 only), class scores. The v8 score of a box is the
# objectness x class score of its v5 twin, so both models decode to the same detections.
BOXES = [
    ((32, 32, 16, 8), 1.0, (0.9, 0.05, 0.0, 0.0)),   # 0: ship 0.9
    ((33, 32, 16, 8), 1.0, (0.8, 0.0, 0.0, 0.0)),    # 1: ship 0.8, IoU 0.88 with box 0 -> suppressed
    ((33, 32, 16, 8), 0.875, (0.0, 0.8, 0.0, 0.0)),  # 2: boat 0.7, other class -> kept
    ((10, 50, 8, 8), 0.5, (0.1, 0.0, 0.0, 0.0)),     # 3: ship 0.05 < 0.1 -> dropped
    ((50, 20, 10, 6), 0.5, (0.0, 0.0, 0.3, 0.0)),    # 4: vessel 0.15 -> kept (low score)
    ((50, 50, 4, 4), 1.0, (0.0, 0.0, 0.0, 0.95)),    # 5: model class 3, mapped to ignore -> dropped
    ((12, 12, 6, 6), 1.0, (0.0, 0.0, 0.0, 0.0)),     # 6: vessel 0.5 x mean(channel 0)
]
CHANNEL_BOX = 6
CHANNEL_CLASS = 2
CHANNEL_GAIN = 0.5


def save(model, path):
    model.ir_version = IR_VERSION
    onnx.checker.check_model(model)
    onnx.save(model, path)


def conv_node(name, inp, out, kernel, stride=1, pad=0):
    return helper.make_node("Conv", [inp, name + "_w", name + "_b"], [out], name=name,
                            kernel_shape=[kernel, kernel], strides=[stride, stride], pads=[pad] * 4)


def tiny(layout, path):
    n = len(BOXES)
    if layout == "v8":
        rows = 4 + NUM_CLASSES
        table = np.zeros((rows, n), dtype=np.float32)
        for i, (box, obj, scores) in enumerate(BOXES):
            table[0:4, i] = box
            table[4:, i] = [obj * s for s in scores]
        out_shape = [1, rows, n]
        gain_index = (4 + CHANNEL_CLASS) * n + CHANNEL_BOX
    else:
        cols = 5 + NUM_CLASSES
        table = np.zeros((n, cols), dtype=np.float32)
        for i, (box, obj, scores) in enumerate(BOXES):
            table[i, 0:4] = box
            table[i, 4] = obj
            table[i, 5:] = scores
        out_shape = [1, n, cols]
        gain_index = CHANNEL_BOX * cols + 5 + CHANNEL_CLASS
    k = table.size
    weights = np.zeros((k, 3, 1, 1), dtype=np.float32)
    weights[gain_index, 0, 0, 0] = CHANNEL_GAIN
    bias = table.reshape(-1).astype(np.float32)
    graph = helper.make_graph(
        [helper.make_node("GlobalAveragePool", ["images"], ["pooled"]),
         conv_node("head", "pooled", "flat", 1),
         helper.make_node("Reshape", ["flat", "shape"], ["output0"])],
        "tiny_" + layout,
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, INPUT, INPUT])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, out_shape)],
        [numpy_helper.from_array(weights, "head_w"), numpy_helper.from_array(bias, "head_b"),
         numpy_helper.from_array(np.array(out_shape, dtype=np.int64), "shape")])
    save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)]), path)


def bad_shape(path):
    out_shape = [1, 2, 3]
    weights = np.zeros((6, 3, 1, 1), dtype=np.float32)
    bias = np.arange(6, dtype=np.float32)
    graph = helper.make_graph(
        [helper.make_node("GlobalAveragePool", ["images"], ["pooled"]),
         conv_node("head", "pooled", "flat", 1),
         helper.make_node("Reshape", ["flat", "shape"], ["output0"])],
        "bad_shape",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, INPUT, INPUT])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, out_shape)],
        [numpy_helper.from_array(weights, "head_w"), numpy_helper.from_array(bias, "head_b"),
         numpy_helper.from_array(np.array(out_shape, dtype=np.int64), "shape")])
    save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)]), path)


def yolo_sized(path, size=640, classes=80):
    """Backbone of stride-2 3x3 convs with two 3x3 convs per stage (widths 16..256, as YOLOv8n), three heads at
    strides 8/16/32 (1x1 conv to 4 + classes channels, sigmoid), concatenated to [1, 4 + classes, anchors]."""
    rng = np.random.RandomState(7)
    nodes, inits = [], []
    macs = 0

    def conv(name, inp, cin, cout, kernel, stride, hw, relu=True, bias_value=0.0, std=None):
        nonlocal macs
        std = std if std is not None else np.sqrt(2.0 / (cin * kernel * kernel))
        inits.append(numpy_helper.from_array(
            (rng.standard_normal((cout, cin, kernel, kernel)) * std).astype(np.float32), name + "_w"))
        inits.append(numpy_helper.from_array(np.full(cout, bias_value, dtype=np.float32), name + "_b"))
        out_hw = hw // stride
        nodes.append(conv_node(name, inp, name + "_y", kernel, stride, kernel // 2))
        macs += cout * cin * kernel * kernel * out_hw * out_hw
        if relu:
            nodes.append(helper.make_node("Relu", [name + "_y"], [name + "_r"]))
            return name + "_r", out_hw
        return name + "_y", out_hw

    x, hw = conv("stem", "images", 3, 16, 3, 2, size)
    widths = [16, 32, 64, 128, 256]
    taps = {}
    for stage in range(1, 5):
        cin, cout = widths[stage - 1], widths[stage]
        x, hw = conv(f"down{stage}", x, cin, cout, 3, 2, hw)
        for rep in range(2):
            x, hw = conv(f"s{stage}_{rep}", x, cout, cout, 3, 1, hw)
        if stage >= 2:
            taps[stage] = (x, cout, hw)
    outs, anchors = [], 0
    attrs = 4 + classes
    for stage, (tap, ch, thw) in taps.items():
        h, _ = conv(f"head{stage}", tap, ch, ch, 3, 1, thw)
        p, _ = conv(f"pred{stage}", h, ch, attrs, 1, 1, thw, relu=False, bias_value=-8.0, std=0.01)
        nodes.append(helper.make_node("Sigmoid", [p], [p + "_s"]))
        shape_name = f"shape{stage}"
        inits.append(numpy_helper.from_array(np.array([1, attrs, thw * thw], dtype=np.int64), shape_name))
        nodes.append(helper.make_node("Reshape", [p + "_s", shape_name], [f"flat{stage}"]))
        outs.append(f"flat{stage}")
        anchors += thw * thw
    nodes.append(helper.make_node("Concat", outs, ["output0"], axis=2))
    graph = helper.make_graph(
        nodes, "yolo_sized",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, size, size])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, attrs, anchors])], inits)
    save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)]), path)
    return macs


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    out_dir = args[0] if args else "."
    os.makedirs(out_dir, exist_ok=True)
    tiny("v8", os.path.join(out_dir, "tiny_v8.onnx"))
    tiny("v5", os.path.join(out_dir, "tiny_v5.onnx"))
    bad_shape(os.path.join(out_dir, "bad_shape.onnx"))
    if "--yolo-sized" in argv:
        macs = yolo_sized(os.path.join(out_dir, "yolo_sized.onnx"))
        print(f"yolo_sized.onnx: {macs / 1e9:.2f} GMAC per 640x640 frame")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
