find_package(CLI11 2.1 REQUIRED)
add_executable(lspbd_cli
  main.cpp
  cli_support.cpp
  cli_help.cpp
  figures.cpp
  cmd_experiment.cpp
  cmd_generate_demos.cpp
  cmd_lasa.cpp
  cmd_lssvm.cpp
  cmd_models.cpp
  cmd_tune.cpp
  cmd_predict.cpp
  cmd_reproduce.cpp
  cmd_train.cpp
  cmd_view.cpp
)
set_target_properties(lspbd_cli PROPERTIES OUTPUT_NAME lspbd)
target_link_libraries(lspbd_cli PRIVATE lspbd::lspbd CLI11::CLI11)
if(LSPBD_BUILD_ROBOT)
  target_sources(lspbd_cli PRIVATE cmd_arm_ik.cpp cmd_simulate.cpp)
  target_link_libraries(lspbd_cli PRIVATE lspbd::robot)
  target_compile_definitions(lspbd_cli PRIVATE LSPBD_WITH_ROBOT)
endif()
target_compile_options(lspbd_cli PRIVATE ${LSPBD_ARCH_FLAGS} -Wall -Wextra -Wno-restrict)
# `lspbd lasa` draws its figures with the Python package of this build tree when it is there.
if(Python3_EXECUTABLE)
  set(lspbd_python_exe ${Python3_EXECUTABLE})
else()
  set(lspbd_python_exe /usr/bin/python3)
endif()
# Only on the file that reads them: absolute paths in every file's flags would defeat ccache between clones.
# In the quick build (one unity file) on the target: a source with definitions of its own would be left out
# of the unity file and parse its headers again (26 + 7 s apart, 23 s together).
set(lspbd_figures_definitions LSPBD_BUILD_PYTHON_PATH="${PROJECT_BINARY_DIR}/python" LSPBD_PYTHON="${lspbd_python_exe}")
if(LSPBD_QUICK_BUILD)
  target_compile_definitions(lspbd_cli PRIVATE ${lspbd_figures_definitions})
else()
  set_source_files_properties(figures.cpp PROPERTIES COMPILE_DEFINITIONS "${lspbd_figures_definitions}")
endif()
install(TARGETS lspbd_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# `lspbd view`: the viewer's script of this build (viewer/), or the installed one.
target_compile_definitions(lspbd_cli PRIVATE LSPBD_VIEWER_BUNDLE_BUILD="${LSPBD_VIEWER_BUNDLE}"
  LSPBD_VIEWER_BUNDLE_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/lspbd/lspbd-viewer.js"
  LSPBD_SOURCE_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
if(LSPBD_HAVE_VIEWER)
  add_dependencies(lspbd_cli lspbd_viewer)
endif()
