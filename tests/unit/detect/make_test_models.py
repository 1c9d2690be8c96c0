#!/usr/bin/env python3
"""Writes the ONNX models of the detect tests and benchmarks into OUT_DIR (default: current directory).

  tiny_v8.onnx    input [1,3,64,64] -> output [1, 4+C, N] (YOLOv8/v9/v11 layout), C=4, N=7
  tiny_v5.onnx    input [1,3,64,64] -> output [1, N, 5+C] (YOLOv5 layout), same boxes
  bad_shape.onnx  input [1,3,64,64] -> output [1, 2, 3] (no YOLO layout)
  tiny_nanodet.onnx input [1,3,32,32] -> NanoDet's per-stride outputs (below)

The random-weight YOLOv8n-architecture network of the latency benchmark is written by make_yolov8n_model.py.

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


# tiny_nanodet.onnx: NanoDet's layout at input 32x32, strides 8 and 16, 2 classes, reg_max 1 (2 bins a side):
# outputs cls_8 [1, 16, 2], dis_8 [1, 16, 8], cls_16 [1, 4, 2], dis_16 [1, 4, 8], constants (Conv biases).
# Stride 8, cell 5 (column 1, row 1, centre (12, 12)): class 1 score 0.9, every side's logits (0, 40), so each
# distance is 1 bin x 8 px: the box (4, 4)-(20, 20). Stride 16, cell 3 (centre (24, 24)): class 0 score 0.6,
# logits (0, 40) left/top and (40, 0) right/bottom: the box (8, 8)-(24, 24). Every other score is 0.
NANODET_INPUT = 32


def nanodet_head(name, values):
    flat = values.reshape(-1).astype(np.float32)
    weights = np.zeros((flat.size, 3, 1, 1), dtype=np.float32)
    shape = np.array([1] + list(values.shape), dtype=np.int64)
    nodes = [conv_node(name + "_conv", "pooled", name + "_flat", 1),
             helper.make_node("Reshape", [name + "_flat", name + "_shape"], [name])]
    inits = [numpy_helper.from_array(weights, name + "_conv_w"), numpy_helper.from_array(flat, name + "_conv_b"),
             numpy_helper.from_array(shape, name + "_shape")]
    return nodes, inits, helper.make_tensor_value_info(name, TensorProto.FLOAT, [int(d) for d in shape])


def tiny_nanodet(path):
    cls8 = np.zeros((16, 2))
    dis8 = np.zeros((16, 8))
    cls8[5, 1] = 0.9
    dis8[5, :] = [0, 40] * 4
    cls16 = np.zeros((4, 2))
    dis16 = np.zeros((4, 8))
    cls16[3, 0] = 0.6
    dis16[3, :] = [0, 40, 0, 40, 40, 0, 40, 0]
    nodes = [helper.make_node("GlobalAveragePool", ["images"], ["pooled"])]
    inits, outs = [], []
    for name, values in (("cls_8", cls8), ("dis_8", dis8), ("cls_16", cls16), ("dis_16", dis16)):
        n, i, o = nanodet_head(name, values)
        nodes += n
        inits += i
        outs.append(o)
    graph = helper.make_graph(nodes, "tiny_nanodet", [helper.make_tensor_value_info(
        "images", TensorProto.FLOAT, [1, 3, NANODET_INPUT, NANODET_INPUT])], outs, inits)
    save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)]), path)


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    out_dir = args[0] if args else "."
    os.makedirs(out_dir, exist_ok=True)
    tiny("v8", os.path.join(out_dir, "tiny_v8.onnx"))
    tiny("v5", os.path.join(out_dir, "tiny_v5.onnx"))
    bad_shape(os.path.join(out_dir, "bad_shape.onnx"))
    tiny_nanodet(os.path.join(out_dir, "tiny_nanodet.onnx"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
