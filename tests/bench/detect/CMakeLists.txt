# Detect latency benchmarks. The ONNX models are generated at build time into the build dir (not committed): the
# tiny test models by tests/unit/detect/make_test_models.py, the random-weight YOLOv8n-architecture network by
# tests/unit/detect/make_yolov8n_model.py. Without a python3 that has onnx the benchmark is skipped.
if(USVT_DETECT_PYTHON)
  set(usvt_detect_bench_model_dir "${CMAKE_BINARY_DIR}/detect_bench_models")
  add_custom_command(OUTPUT "${usvt_detect_bench_model_dir}/tiny_v8.onnx"
    COMMAND "${USVT_DETECT_PYTHON}" "${USVT_SOURCE_DIR}/tests/unit/detect/make_test_models.py"
            "${usvt_detect_bench_model_dir}"
    DEPENDS "${USVT_SOURCE_DIR}/tests/unit/detect/make_test_models.py"
    COMMENT "Generating the detect benchmark tiny ONNX models")
  add_custom_command(OUTPUT "${usvt_detect_bench_model_dir}/yolov8n_random.onnx"
    COMMAND "${USVT_DETECT_PYTHON}" "${USVT_SOURCE_DIR}/tests/unit/detect/make_yolov8n_model.py"
            "${usvt_detect_bench_model_dir}/yolov8n_random.onnx"
    DEPENDS "${USVT_SOURCE_DIR}/tests/unit/detect/make_yolov8n_model.py"
    COMMENT "Generating the random-weight YOLOv8n-architecture ONNX network")
  add_custom_target(usvt_detect_bench_models
    DEPENDS "${usvt_detect_bench_model_dir}/yolov8n_random.onnx" "${usvt_detect_bench_model_dir}/tiny_v8.onnx")
  usvt_add_benchmark(usvt_detect_bench SOURCES detect_bench.cpp
                     LIBS usvt::detect opencv_core opencv_imgproc opencv_imgcodecs)
  target_compile_definitions(usvt_detect_bench PRIVATE USVT_DETECT_BENCH_MODEL_DIR="${usvt_detect_bench_model_dir}")
  add_dependencies(usvt_detect_bench usvt_detect_bench_models)
endif()
