find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(GoogleTest)

add_library(lspbd_test_support STATIC support/alloc_counter.cpp)
target_include_directories(lspbd_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lspbd_test_support PUBLIC lspbd::lspbd GTest::gtest GTest::gtest_main)

pkg_check_modules(MATIO_T REQUIRED IMPORTED_TARGET matio)
add_executable(lspbd_tests
  learn/test_lssvm.cpp
  io/test_demonstrations.cpp
  io/test_kinesthetic.cpp
  preprocess/test_preprocess.cpp
  preprocess/test_repair.cpp
  io/test_io.cpp
  learn/test_model_file.cpp
  motion/test_motion_model.cpp
  motion/test_registry.cpp
  reproduce/test_reproduction.cpp
  reproduce/test_generator.cpp
  reproduce/test_step_guarantee.cpp
  reproduce/test_modulation.cpp
  reproduce/test_barrier.cpp
  motion/test_velocity_field.cpp
  core/test_geometry.cpp
  evaluate/test_metrics.cpp
  evaluate/test_convergence_check.cpp
  evaluate/test_fidelity.cpp
  task/test_task.cpp
  task/test_sensors.cpp
  task/test_training.cpp
  task/test_real_recordings.cpp
  task/test_tune.cpp
  task/test_view.cpp
  reproduce/test_safety.cpp
  io/test_atomic_write.cpp
  learn/test_model_selection.cpp
  learn/test_clf_objective.cpp
  motion/test_gmr.cpp
  motion/test_stable_ds.cpp
  motion/test_stable_ds2.cpp
  motion/test_goal_anchor.cpp
  motion/test_directional_derivative.cpp
  benchmark/test_lasa.cpp
  core/test_vexp.cpp
  core/test_parallel.cpp
  perception/test_depth_camera.cpp perception/test_obstacle_map.cpp perception/test_map_thread.cpp
)
target_link_libraries(lspbd_tests PRIVATE lspbd_test_support PkgConfig::MATIO_T)
target_include_directories(lspbd_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)  # test_vexp: the private kernels
target_compile_options(lspbd_tests PRIVATE ${LSPBD_ARCH_FLAGS} -Wno-restrict)
target_compile_definitions(lspbd_tests PRIVATE
  LSPBD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LSPBD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  LSPBD_MODELS_DIR_FOR_TESTS="${PROJECT_SOURCE_DIR}/models"
  LSPBD_DEFAULT_LASA_DIR="${PROJECT_SOURCE_DIR}/../shared/data/lasa")
gtest_discover_tests(lspbd_tests DISCOVERY_TIMEOUT 60)

# The arm layer (kinematics, control loops, MuJoCo simulation).
if(LSPBD_BUILD_ROBOT)
  add_executable(lspbd_robot_tests robot/test_arm.cpp robot/test_observer.cpp sim/test_sim.cpp sim/test_link_avoidance.cpp sim/test_sensed_sim.cpp
    sim/test_contact.cpp sim/test_tool_path_ik.cpp)
  target_link_libraries(lspbd_robot_tests PRIVATE lspbd_test_support lspbd::robot mujoco::mujoco)
  target_include_directories(lspbd_robot_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)  # sim/human_contact.hpp
  target_compile_options(lspbd_robot_tests PRIVATE ${LSPBD_ARCH_FLAGS} -Wno-restrict -Wno-array-bounds)
  target_compile_definitions(lspbd_robot_tests PRIVATE LSPBD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                                       LSPBD_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  gtest_discover_tests(lspbd_robot_tests DISCOVERY_TIMEOUT 60)
  # `lspbd arm ik` and `lspbd simulate` end to end.
  add_test(NAME cli_arm COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_arm.py
    $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples)
  set_tests_properties(cli_arm PROPERTIES TIMEOUT 600)
endif()

# The command-line contract: exit codes, messages, nothing written on error.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.sh $<TARGET_FILE:lspbd_cli>
  ${CMAKE_CURRENT_SOURCE_DIR}/data)

# find_package(lspbd) from another project, against the installed package.
add_test(NAME consumer_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh
  ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_COMMAND})
set_tests_properties(consumer_package PROPERTIES RUN_SERIAL TRUE)

# Obstacles only a depth camera sees (examples/paper_task_seen.yaml): reproduce --task end to end.
add_test(NAME cli_sensors COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_sensors.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples)
# End to end on the bundled synthetic demonstrations: train, predict, reproduce.
add_test(NAME cli_models COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_models.sh $<TARGET_FILE:lspbd_cli>
  ${PROJECT_SOURCE_DIR}/examples)

# The experiment, tuning and task-file errors through the CLI, on the bundled replica task.
add_test(NAME cli_task COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_task.sh $<TARGET_FILE:lspbd_cli>
  ${PROJECT_SOURCE_DIR}/examples)

# Python: pytest on the bindings (results equal the CLI's), and the Python examples.
if(LSPBD_BUILD_PYTHON)
  set(LSPBD_PY_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python;LSPBD_CLI=$<TARGET_FILE:lspbd_cli>;MPLBACKEND=Agg")
  add_test(NAME python_bindings COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_bindings PROPERTIES ENVIRONMENT "${LSPBD_PY_ENV}")
endif()
if(LSPBD_BUILD_PYTHON)
  add_test(NAME example_tutorial_py COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/tutorial.py
    ${CMAKE_CURRENT_BINARY_DIR}/tutorial_figures)
  set_tests_properties(example_tutorial_py PROPERTIES ENVIRONMENT "${LSPBD_PY_ENV}")
endif()

# The LASA benchmark end to end on two real shapes, its metrics recomputed from its files (skipped without
# a LASA copy).
add_test(NAME cli_lasa COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_lasa.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/../shared/data/lasa)
set_tests_properties(cli_lasa PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# Issue 20 part 5: suggestions for mistyped names, stated ranges, the named slips' messages, each command's
# --help example, the bash completion.
add_test(NAME cli_usability COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_usability.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_usability PROPERTIES TIMEOUT 600)
add_test(NAME cli_time_scale COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_time_scale.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_time_scale PROPERTIES TIMEOUT 900)
if(LSPBD_BUILD_PYTHON)
  # The committed type stubs (python/lspbd/_lspbd.pyi) are those of the module built here.
  add_test(NAME python_stubs COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/gen-stubs --check
    ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/python/lspbd/_lspbd.pyi)
endif()

# The bad-input corpus through every reader; the error catalogue in sync with the code.
add_test(NAME cli_bad_inputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_bad_inputs.sh $<TARGET_FILE:lspbd_cli>
  ${CMAKE_CURRENT_SOURCE_DIR}/data/bad ${PROJECT_SOURCE_DIR}/examples)
# The hardening corpus (issue 18): hostile inputs and invocations, each with its exit code and message, and
# nothing written on failure (tests/hardening/cases/, one file per class of failure).
add_test(NAME hardening_corpus COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hardening/run_corpus.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/python)
set_tests_properties(hardening_corpus PROPERTIES TIMEOUT 900 LABELS hardening)
# The adversarial pass (issue 18): 420 hostile cases from a fixed seed; 0 crashes, 0 exit-1s, 0 partial
# outputs, peak memory under 200 MB (tests/hardening/README.md: how to run more).
add_test(NAME hardening_adversarial COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hardening/adversarial.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR} --seed 1 --cases 420 --jobs 2)
set_tests_properties(hardening_adversarial PROPERTIES TIMEOUT 600 LABELS "hardening;adversarial" PROCESSORS 2)
# SIGTERM and SIGINT sent while `lspbd lasa` has its outputs half staged: nothing left, ended by the signal.
add_test(NAME hardening_signal_during_write COMMAND ${Python3_EXECUTABLE}
  ${CMAKE_CURRENT_SOURCE_DIR}/hardening/signal_during_write.py $<TARGET_FILE:lspbd_cli> 4)
set_tests_properties(hardening_signal_during_write PROPERTIES TIMEOUT 300 LABELS hardening)
add_test(NAME error_catalogue COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/error-catalogue --check
  ${PROJECT_SOURCE_DIR}/docs/errors.md)

# The fuzz targets' seeds and past crashes, replayed by a plain driver (no libFuzzer needed).
foreach(t fuzz_demo_csv fuzz_matrix_csv fuzz_task_yaml fuzz_model_json fuzz_lasa_mat fuzz_lssvm_fit)
  add_executable(${t}_replay ${PROJECT_SOURCE_DIR}/fuzz/${t}.cpp ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_link_libraries(${t}_replay PRIVATE lspbd::lspbd)
  target_include_directories(${t}_replay PRIVATE ${PROJECT_SOURCE_DIR}/src)
  add_test(NAME ${t}_replay COMMAND ${t}_replay ${PROJECT_SOURCE_DIR}/fuzz/seeds/${t})
endforeach()
if(LSPBD_BUILD_ROBOT)
  add_executable(fuzz_urdf_replay ${PROJECT_SOURCE_DIR}/fuzz/fuzz_urdf.cpp ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_link_libraries(fuzz_urdf_replay PRIVATE lspbd::robot)
  add_test(NAME fuzz_urdf_replay COMMAND fuzz_urdf_replay ${PROJECT_SOURCE_DIR}/fuzz/seeds/fuzz_urdf)
  add_executable(fuzz_mjcf_replay ${PROJECT_SOURCE_DIR}/fuzz/fuzz_mjcf.cpp ${PROJECT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_link_libraries(fuzz_mjcf_replay PRIVATE lspbd::robot)
  target_compile_definitions(fuzz_mjcf_replay PRIVATE LSPBD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                                      LSPBD_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME fuzz_mjcf_replay COMMAND fuzz_mjcf_replay ${PROJECT_SOURCE_DIR}/fuzz/seeds/fuzz_mjcf)
endif()

# The CLI's main paths under valgrind memcheck.
add_test(NAME cli_valgrind COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_valgrind.sh $<TARGET_FILE:lspbd_cli>
  ${PROJECT_SOURCE_DIR}/examples)

# `make demo`'s script end to end (the experiment, the tuning and the figures) on this build.
if(LSPBD_BUILD_PYTHON)
  add_test(NAME make_demo COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/demo ${PROJECT_BINARY_DIR}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(make_demo PROPERTIES PASS_REGULAR_EXPRESSION "figures: out/experiment/figures/" RUN_SERIAL TRUE)
endif()

# The layers (scripts/layers.txt): no include goes up; a planted back-edge of each kind is caught.
add_test(NAME layer_check COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers/test_check_layers.sh ${PROJECT_SOURCE_DIR})

# A new user's path with no options on noisy 3-D reaches: every reproduction ends within 1 mm of the goal.
add_test(NAME cli_defaults COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli_defaults.py
  $<TARGET_FILE:lspbd_cli>)
set_tests_properties(cli_defaults PROPERTIES TIMEOUT 600)

# The paper task, every seeded draw, the stable models avoiding the obstacles: con 100%, suc >= 98%,
# recomputed from the written trajectories by the test's own geometry.
add_test(NAME cli_paper_draws COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_paper_draws.py
  $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_paper_draws PROPERTIES TIMEOUT 900)

# The browser viewer (lspbd view, --view) in headless chromium: a good page passes, a broken script fails.
if(LSPBD_BUILD_APPS AND LSPBD_BUILD_ROBOT)
  foreach(mode good broken errors)
    add_test(NAME viewer_browser_${mode} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/test_viewer.sh
      $<TARGET_FILE:lspbd_cli> ${PROJECT_SOURCE_DIR}/examples ${PROJECT_SOURCE_DIR}/viewer ${LSPBD_VIEWER_BUNDLE} ${mode})
    set_tests_properties(viewer_browser_${mode} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
  endforeach()
endif()
# The viewer's drawing of the depth cameras' perception, on a hand-made scene (needs no CLI).
if(LSPBD_HAVE_VIEWER)
  add_test(NAME viewer_browser_perception COMMAND ${LSPBD_NODE} ${PROJECT_SOURCE_DIR}/viewer/test/check-perception.mjs
    ${LSPBD_VIEWER_BUNDLE} ${PROJECT_SOURCE_DIR}/viewer/test/perception-scene.json
    ${CMAKE_CURRENT_BINARY_DIR}/viewer_perception.html ${CMAKE_CURRENT_BINARY_DIR}/viewer_perception.png)
  set_tests_properties(viewer_browser_perception PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
