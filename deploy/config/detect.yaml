# usvt-detect configuration (docs/detect.md lists every key). Defaults shown; all keys optional except
# detect.onnx.model (backend onnx) and detect.file.det_path (backend file).
detect:
  backend: auto                 # auto | classic | onnx | file. auto: onnx with onnx.model if that file exists,
                                # else with the model deploy/get-models installs (preset nanodet) if present,
                                # else classic; the start-up log says which
  score_threshold: 0.1          # low threshold: the tracker's second association stage uses 0.1..0.6 boxes
  max_detections: 300           # per frame, highest scores first
  onnx:
    # model: /opt/usvt/models/yolov9t-usv.onnx
    # preset: none              # none: the values below; nanodet: NanoDet-g 416's (docs/detect.md), the
    #                           # default when auto picks the installed model. Keys set here override a preset.
    # Values of preset none (uncomment to set; a key set here also overrides preset nanodet):
    # input_width: 640
    # input_height: 640
    # channel_order: rgb        # rgb | bgr (network input order; frames arrive BGR)
    # scale: 0.00392156862745098  # input = (pixel * scale - mean) / std, per network channel
    # mean: [0.0, 0.0, 0.0]
    # std: [1.0, 1.0, 1.0]
    # pad_value: 114            # letterbox border grey
    # letterbox: pad            # pad (resize, pad right/bottom odd pixel) | center_warp (NanoDet's warp)
    # layout: auto              # auto | v5 ([1, N, 5+C]) | v8 ([1, 4+C, N], also YOLOv9/v10/v11) | nanodet
    # nms_iou: 0.45             # class-aware NMS (nanodet: 0.6)
    # classes: usvt             # usvt: model classes mapped by class_map | coco: the 80 COCO classes, by coco_map
    # class_map: [ship, boat, vessel]  # model class i -> usvt class; "ignore" drops a model class
    # coco_map: ["boat:boat"]   # classes coco: "<COCO name>:<ship|boat|vessel|ignore>"; unlisted classes dropped
    # strides: [8, 16, 32]      # layout nanodet: strides, bins per side - 1, outputs (scores, distances per stride)
    # reg_max: 10
    # outputs: [cls_8, dis_8, cls_16, dis_16, cls_32, dis_32]
    # max_candidates: 30000
    device: cpu                 # cpu | cuda | cuda_fp16 (OpenCV DNN's CUDA backend; needs OpenCV built with CUDA)
  file:
    # det_path: images/test/seq/det/det.txt
    class: boat                 # det.txt has no class column
  classic:
    decode_reduction: 4         # JPEG decoded at 1/4 size (1, 2, 4, 8)
    work_width: 480             # [px]
    water_threshold: 4.0
    water_guard: 4.0
    water_step: 2.0
    water_step_baseline_frac: 0.004  # water_step also against the water pixel this x width back (>= 1 px)
    min_water_frac: 0.02
    leak_growth_frac: 0.2
    reference_follow: 0.3
    deviation_threshold: 4.0
    noise_floor: 6.0
    noise_ceiling: 8.0
    shore_close_frac: 0.15
    dip_min_px: 2
    shore_band_px: 2            # rows above the shoreline compared with the bank's colour along it (0: off)
    shore_band_window_frac: 0.25  # half-width of the along-shore median (the bank's colour)
    shore_band_contrast: 80.0   # [grey levels] a band column this far from the bank's colour is an object
    shore_band_min_run_px: 3    # narrower runs are snow or glitter
    min_area_px: 6
    max_width_frac: 0.4
    max_aspect: 12.0
    despeckle: true
    close_kernel_px: 5
    rise_contrast: 20.0
    rise_min_fraction: 0.25
    rise_max_ratio: 0.6
    nms_iou: 0.5
    box_padding_frac: 0.0
    waterline_weight: 0.8       # score x (1 - weight x share of bottom columns not on water)
    dark_water_level: 80.0      # [grey] score x min(1, water brightness / this) (0: off)
    min_aspect_for_full_score: 1.5  # score x min(1, (width / height) / this): tall blobs are the bank (0: off)
    class: boat
  motion:
    enabled: true               # publish FrameDetections.motion (camera-motion compensation for the tracker)
    work_width: 320
    max_features: 200
    feature_quality: 0.01
    min_feature_distance_px: 8.0
    min_features: 12
    min_inliers: 8
    ransac_reproj_px: 2.0
