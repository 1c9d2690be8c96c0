# Detect latency benchmarks. The ONNX models (tiny test models and the YOLOv8n-sized network) are generated at
# build time by tests/unit/detect/make_test_models.py; without a python3 that has onnx the benchmark is skipped.
if(USVT_DETECT_PYTHON)
  set(usvt_detect_bench_model_dir "${CMAKE_BINARY_DIR}/detect_bench_models")
  add_custom_command(OUTPUT "${usvt_detect_bench_model_dir}/yolo_sized.onnx" "${usvt_detect_bench_model_dir}/tiny_v8.onnx"
    COMMAND "${USVT_DETECT_PYTHON}" "${USVT_SOURCE_DIR}/tests/unit/detect/make_test_models.py"
            "${usvt_detect_bench_model_dir}" --yolo-sized
    DEPENDS "${USVT_SOURCE_DIR}/tests/unit/detect/make_test_models.py"
    COMMENT "Generating the detect benchmark ONNX models")
  add_custom_target(usvt_detect_bench_models
    DEPENDS "${usvt_detect_bench_model_dir}/yolo_sized.onnx" "${usvt_detect_bench_model_dir}/tiny_v8.onnx")
  usvt_add_benchmark(usvt_detect_bench SOURCES detect_bench.cpp
                     LIBS usvt::detect opencv_core opencv_imgproc opencv_imgcodecs)
  target_compile_definitions(usvt_detect_bench PRIVATE USVT_DETECT_BENCH_MODEL_DIR="${usvt_detect_bench_model_dir}")
  add_dependencies(usvt_detect_bench usvt_detect_bench_models)
endif()
