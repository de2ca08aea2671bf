colonsim_add_test(app_test SOURCES evaluation_test.cc DEPS colonsim_app)
# the shipped policy's navigation metrics must not regress
if(EXISTS ${COLONSIM_ROOT}/assets/policies/dvc_c0.ckpt)
  add_test(NAME policy_regression COMMAND bash ${COLONSIM_ROOT}/tools/regression.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(policy_regression PROPERTIES TIMEOUT 900)
endif()
