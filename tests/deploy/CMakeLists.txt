# deploy/ scripts, run as the user runs them.
add_test(NAME Deploy.ShmCleanRemovesOnlyUnusedFastDdsFiles
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_shm_clean.sh ${CMAKE_SOURCE_DIR}/deploy/shm-clean.sh)
set_tests_properties(Deploy.ShmCleanRemovesOnlyUnusedFastDdsFiles PROPERTIES LABELS deploy)
