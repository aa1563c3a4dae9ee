# Experiment tooling (tools/sweep, tools/optimize, tools/experiment --quick) against THIS build's real plant.
# The pytest files are named ctest_*.py so that the top-level pytest run (testpaths = tests) does not collect
# them: they need the plant binary, which ctest passes in SEAT_PLANT / SEAT_BUILD_DIR.
if(TARGET roller_plant)
  # cluster: a dask scheduler and two dask workers on loopback (GUIDE.md's multi-machine recipe), one killed
  foreach(t sweep sweep_sil sweep_sil_stop optimize experiment_quick calibrate cluster)
    add_test(NAME experiment.${t}
             COMMAND ${SEAT_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/ctest_${t}.py)
    set_tests_properties(experiment.${t} PROPERTIES
      ENVIRONMENT "SEAT_PLANT=$<TARGET_FILE:roller_plant>;SEAT_BUILD_DIR=${CMAKE_BINARY_DIR}"
      TIMEOUT 400 PROCESSORS 2 LABELS experiment)
  endforeach()
  # 12 plant runs of 120 s plus their independent re-runs: longer than the others
  set_tests_properties(experiment.calibrate PROPERTIES TIMEOUT 900)
endif()
