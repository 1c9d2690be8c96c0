# unit tests: detect. The ONNX test models are written at build time by make_test_models.py (needs a python3
# with the onnx module: Debian's python3-onnx); without one the onnx tests are left out with a warning.
set(usvt_detect_test_sources decode_test.cpp nanodet_test.cpp config_test.cpp classic_test.cpp motion_test.cpp)
if(TARGET usvt_dataset)
  get_target_property(usvt_detect_dataset_sources usvt_dataset SOURCES)
  if("src/mot.cpp" IN_LIST usvt_detect_dataset_sources)
    list(APPEND usvt_detect_test_sources file_test.cpp)
    set(usvt_detect_have_file_backend ON)
  endif()
endif()
set(usvt_detect_test_defs "")
if(usvt_detect_have_file_backend)
  list(APPEND usvt_detect_test_defs USVT_TEST_FILE_BACKEND=1)
endif()

if(NOT USVT_DETECT_PYTHON)
  foreach(candidate_dir "" "/usr/bin")
    unset(usvt_detect_python_candidate CACHE)
    if(candidate_dir STREQUAL "")
      find_program(usvt_detect_python_candidate NAMES python3)
    else()
      find_program(usvt_detect_python_candidate NAMES python3 PATHS "${candidate_dir}" NO_DEFAULT_PATH)
    endif()
    if(usvt_detect_python_candidate)
      execute_process(COMMAND "${usvt_detect_python_candidate}" -c "import onnx, numpy"
                      RESULT_VARIABLE usvt_detect_python_rc OUTPUT_QUIET ERROR_QUIET)
      if(usvt_detect_python_rc EQUAL 0)
        set(USVT_DETECT_PYTHON "${usvt_detect_python_candidate}" CACHE FILEPATH
            "python3 with the onnx module (detect test models)")
        break()
      endif()
    endif()
  endforeach()
  unset(usvt_detect_python_candidate CACHE)
endif()

if(USVT_DETECT_PYTHON)
  set(USVT_DETECT_MODEL_DIR "${CMAKE_BINARY_DIR}/detect_models")
  set(usvt_detect_models "${USVT_DETECT_MODEL_DIR}/tiny_v8.onnx" "${USVT_DETECT_MODEL_DIR}/tiny_v5.onnx"
                         "${USVT_DETECT_MODEL_DIR}/bad_shape.onnx" "${USVT_DETECT_MODEL_DIR}/tiny_nanodet.onnx")
  add_custom_command(OUTPUT ${usvt_detect_models}
    COMMAND "${USVT_DETECT_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/make_test_models.py" "${USVT_DETECT_MODEL_DIR}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/make_test_models.py"
    COMMENT "Generating the detect test ONNX models")
  # YOLOv8n architecture at 320x320 with its numpy reference output (the benchmark uses 640x640).
  set(usvt_detect_yolov8n "${USVT_DETECT_MODEL_DIR}/yolov8n_random_320.onnx")
  add_custom_command(OUTPUT "${usvt_detect_yolov8n}" "${USVT_DETECT_MODEL_DIR}/yolov8n_random_320.f32"
    COMMAND "${USVT_DETECT_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/make_yolov8n_model.py" "${usvt_detect_yolov8n}"
            --size 320 --reference "${USVT_DETECT_MODEL_DIR}/yolov8n_random_320.f32"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/make_yolov8n_model.py"
    COMMENT "Generating the YOLOv8n-architecture test network")
  # A small TF.js graph in the pattern of the shipped NanoDet, its numpy reference, and its conversion by the
  # project's converter (services/detect/models/tfjs_to_onnx.py).
  set(usvt_detect_tfjs_fixture "${USVT_DETECT_MODEL_DIR}/tfjs_fixture/converted.onnx")
  add_custom_command(OUTPUT "${usvt_detect_tfjs_fixture}"
    COMMAND "${USVT_DETECT_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/make_tfjs_fixture.py"
            "${USVT_SOURCE_DIR}/services/detect/models/tfjs_to_onnx.py" "${USVT_DETECT_MODEL_DIR}/tfjs_fixture"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/make_tfjs_fixture.py" "${USVT_SOURCE_DIR}/services/detect/models/tfjs_to_onnx.py"
    COMMENT "Converting the TF.js test graph with tfjs_to_onnx.py")
  add_custom_target(usvt_detect_test_models DEPENDS ${usvt_detect_models} "${usvt_detect_yolov8n}"
                    "${usvt_detect_tfjs_fixture}")
  list(APPEND usvt_detect_test_sources onnx_test.cpp yolov8n_test.cpp tfjs_convert_test.cpp)
  list(APPEND usvt_detect_test_defs USVT_DETECT_MODEL_DIR="${USVT_DETECT_MODEL_DIR}")
else()
  message(WARNING "detect: no python3 with the onnx module found; the onnx backend tests are not built")
endif()

usvt_add_test(usvt_detect_tests SOURCES ${usvt_detect_test_sources}
              LIBS usvt::detect opencv_core opencv_imgproc opencv_imgcodecs opencv_dnn LABELS unit)
if(USVT_DETECT_PYTHON)
  add_dependencies(usvt_detect_tests usvt_detect_test_models)
endif()
target_compile_definitions(usvt_detect_tests PRIVATE ${usvt_detect_test_defs})
