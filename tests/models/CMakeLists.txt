# The pretrained detector (deploy/get-models) on real photos. Each test fetches what it needs into the user's
# cache (model, darknet's photos, TensorFlow.js) and is skipped (exit 77) with the reason when it cannot.
foreach(mode classes tfjs)
  add_test(NAME detect_nanodet_photos_${mode}
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/nanodet_photos.sh" "${CMAKE_BINARY_DIR}" "${USVT_SOURCE_DIR}" ${mode})
  set_tests_properties(detect_nanodet_photos_${mode} PROPERTIES LABELS "models" TIMEOUT 1500 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK usvt_model_cache)
endforeach()
