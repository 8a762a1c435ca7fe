cmake_minimum_required(VERSION 3.25)
project(lspbd VERSION 0.1.0 DESCRIPTION "Programming by demonstration with LS-SVM" LANGUAGES CXX)

option(LSPBD_BUILD_APPS "Build the lspbd command-line tool" ON)
option(LSPBD_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(LSPBD_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
# Unity builds and precompiled headers, for pip install (see where it is used, below).
option(LSPBD_QUICK_BUILD "Unity builds and precompiled headers (for pip install)" OFF)
# The exact fit's Cholesky factorisation on every core through OpenBLAS's LAPACK (OFF: Eigen, one core).
option(LSPBD_USE_OPENBLAS "Factorise large LS-SVM systems with OpenBLAS's threaded LAPACK" ON)
# Portable by default: x86-64-v3 (AVX2, FMA) runs on this project's machines and under their valgrind,
# which lacks AVX-512 (so not -march=native). Override with -DLSPBD_ARCH_FLAGS=... (empty for none).
set(LSPBD_ARCH_FLAGS "-march=x86-64-v3" CACHE STRING "Architecture flags for lspbd's own targets")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG" CACHE STRING "" FORCE)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# Hidden symbols in everything we build: our Eigen template instances (AVX, 32-byte alignment) must not
# interpose the ones inside shared libraries built with Eigen's defaults (orocos-kdl crashed on an AVX
# load of its own 16-byte aligned memory when our executable exported them).
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(ZLIB REQUIRED)  # the .mat reader inflates compressed elements to check them (libmatio uses it too)
if(LSPBD_USE_OPENBLAS)
  set(BLA_VENDOR OpenBLAS)  # OpenBLAS carries LAPACK; Debian's libopenblas-dev (scripts/install-deps)
  find_package(LAPACK REQUIRED)
endif()

# One library, its sources by layer (lower before higher; docs/design.md, cmake/layers.txt).
# Published figures (data/published/) embedded at build time: the numbers live only in the data files.
file(READ ${PROJECT_SOURCE_DIR}/data/published/seds_lasa.json LSPBD_SEDS_LASA_JSON)
configure_file(src/benchmark/published.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/published.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/published/seds_lasa.json)

add_library(lspbd
  src/core/kernel.cpp
  src/core/geometry.cpp
  src/core/parse.cpp
  src/core/statistics.cpp
  src/core/detail/json.cpp
  src/core/detail/lapack.cpp
  src/core/parallel.cpp
  src/perception/depth_camera.cpp
  src/perception/obstacle_map.cpp
  src/perception/obstacle_clusters.cpp
  src/perception/map_thread.cpp
  src/perception/camera_feed.cpp
  src/io/cleanup.cpp
  src/io/demonstrations.cpp
  src/io/io.cpp
  src/io/kinesthetic.cpp
  src/io/lasa_mat.cpp
  src/io/model_file.cpp
  src/preprocess/preprocess.cpp
  src/preprocess/repair.cpp
  src/learn/lssvm.cpp
  src/learn/nystrom.cpp
  src/learn/model_selection.cpp
  src/learn/clf.cpp
  src/learn/lssvm_file.cpp
  src/motion/motion_model.cpp
  src/motion/registry.cpp
  src/motion/lssvm_model.cpp
  src/learn/gmm.cpp
  src/motion/gmr.cpp
  src/motion/stable_ds.cpp
  src/motion/stable_ds2.cpp
  src/motion/velocity_field.cpp
  src/reproduce/modulation.cpp
  src/reproduce/options.cpp
  src/reproduce/generator.cpp
  src/reproduce/step_control.cpp
  src/reproduce/reproduction.cpp
  src/evaluate/metrics.cpp
  src/evaluate/similarity.cpp
  src/evaluate/convergence_check.cpp
  src/evaluate/fidelity.cpp
  src/task/task.cpp
  src/task/collisions.cpp
  src/task/sensors.cpp
  src/task/task_data.cpp
  src/task/experiment.cpp
  src/task/paper_configs.cpp
  src/task/training.cpp
  src/task/tune.cpp
  src/task/view.cpp
  src/task/view_perception.cpp
  src/benchmark/lasa.cpp
  src/benchmark/lasa_methods.cpp
  src/benchmark/lasa_report.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/published.cpp
)
add_library(lspbd::lspbd ALIAS lspbd)
target_compile_features(lspbd PUBLIC cxx_std_20)
target_include_directories(lspbd
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(lspbd PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE PkgConfig::MATIO ZLIB::ZLIB yaml-cpp)
if(LSPBD_USE_OPENBLAS)
  target_link_libraries(lspbd PRIVATE LAPACK::LAPACK)
  target_compile_definitions(lspbd PRIVATE LSPBD_HAVE_LAPACK=1)
endif()
# ABI between lspbd (built with AVX) and code built without it: Eigen would align fixed-size members
# (Isometry3d, Matrix4d) to 32 bytes with AVX and 16 without, so a struct such as lspbd::Task would have two
# sizes (a fuzzer found the overflow). Static alignment is capped at 16 everywhere; heap blocks are aligned
# to 32 everywhere, so a matrix allocated by either side suits both.
target_compile_definitions(lspbd PUBLIC EIGEN_MAX_ALIGN_BYTES=32 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
# -Wno-restrict: g++ 12 false positive on std::string concatenation at -O3 (GCC bug 105329).
target_compile_options(lspbd PRIVATE ${LSPBD_ARCH_FLAGS} -Wall -Wextra -Wpedantic -Wno-restrict)
set_target_properties(lspbd PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The arm layer (kinematics from a URDF with KDL + urdfdom, control loops, MuJoCo simulation): a library of
# its own, so that the core needs none of these.
option(LSPBD_BUILD_ROBOT "Build the arm layer (orocos-kdl, urdfdom, MuJoCo)" ON)
if(LSPBD_BUILD_ROBOT)
  find_package(orocos_kdl REQUIRED)
  find_package(urdfdom REQUIRED)
  find_package(mujoco REQUIRED)
  # TinyXML: the XML library urdfdom reads with; lspbd checks the joint graph with it first (src/robot/arm.cpp).
  find_path(TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
  find_library(TINYXML_LIBRARY tinyxml REQUIRED)
  add_library(lspbd_robot
    src/robot/arm.cpp
    src/robot/diff_ik.cpp
    src/robot/admittance.cpp
    src/robot/controller.cpp
    src/robot/observer.cpp
    src/sim/simulation.cpp
    src/sim/human_contact.cpp
    src/sim/run.cpp
    src/sim/tool_path_ik.cpp
    src/sim/sim_camera.cpp
  )
  add_library(lspbd::robot ALIAS lspbd_robot)
  target_link_libraries(lspbd_robot PUBLIC lspbd PRIVATE ${orocos_kdl_LIBRARIES} ${urdfdom_TARGETS} mujoco::mujoco
                                                        ${TINYXML_LIBRARY})
  target_include_directories(lspbd_robot PRIVATE ${PROJECT_SOURCE_DIR}/src ${orocos_kdl_INCLUDE_DIRS} ${TINYXML_INCLUDE_DIR})
  # -Wno-array-bounds: g++ 12 false positive on Eigen fixed-size vectors under AVX (GCC bug 106247).
  target_compile_options(lspbd_robot PRIVATE ${LSPBD_ARCH_FLAGS} -Wall -Wextra -Wno-restrict -Wno-array-bounds)
  # Only where it is read (src/sim/simulation.cpp, the robot tests): an absolute path in every target's flags
  # would defeat ccache between clones (pip install from a fresh clone). In the quick build the one unity
  # file holds simulation.cpp anyway, and a source with definitions of its own is left out of it (CMake's
  # rule; its headers parsed twice: robot 33 + 14 s apart, 38 s together).
  if(LSPBD_QUICK_BUILD)
    target_compile_definitions(lspbd_robot PRIVATE LSPBD_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  else()
    set_source_files_properties(src/sim/simulation.cpp PROPERTIES COMPILE_DEFINITIONS
                                LSPBD_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  endif()
  set_target_properties(lspbd_robot PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

if(LSPBD_BUILD_APPS)
  add_subdirectory(viewer)
  add_subdirectory(apps)
endif()
# Before the tests, which register the Python ones only when the module is built.
option(LSPBD_BUILD_PYTHON "Build the Python bindings (pybind11)" ON)
set(LSPBD_PYTHON_INSTALL_DIR "" CACHE PATH "Where `cmake --install` puts the Python package (empty: not installed)")
if(LSPBD_BUILD_PYTHON)
  add_subdirectory(python/bindings)
endif()

# A cold build in fewer CPU seconds, for `pip install` (setup.py turns it on): unity builds (each source
# parsed Eigen's, nlohmann/json's, CLI11's or pybind11's headers again and compiled the same inline functions
# and template instances again), and the heavy headers of each target precompiled once. Off by default:
# ccache does not cache compilations that use a precompiled header unless configured for it (sloppiness
# pch_defines,time_macros), and the developer builds here live on ccache.
# Code generation is the same (same flags, same optimisation level). The option itself is declared at the top.
if(LSPBD_QUICK_BUILD)
  target_precompile_headers(lspbd PRIVATE <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp> <string> <vector>
                                          <optional> <memory>)
  # The library in three unity files grouped by the templates they instantiate, so that each heavy
  # instance is compiled once: Eigen's eigen solvers and SVD (the fits), the other numerics, and the files
  # and tasks (nlohmann/json, yaml-cpp). Each file's cost measured alone, with the precompiled header.
  set_target_properties(lspbd PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(src/core/kernel.cpp src/core/statistics.cpp src/core/parallel.cpp
    src/core/detail/lapack.cpp src/learn/lssvm.cpp src/learn/nystrom.cpp src/learn/clf.cpp
    src/learn/model_selection.cpp src/motion/stable_ds.cpp PROPERTIES UNITY_GROUP fits)
  set_source_files_properties(src/core/geometry.cpp src/preprocess/preprocess.cpp src/preprocess/repair.cpp src/learn/gmm.cpp
    src/motion/gmr.cpp src/motion/motion_model.cpp src/motion/lssvm_model.cpp src/motion/stable_ds2.cpp
    src/motion/velocity_field.cpp src/motion/registry.cpp src/reproduce/modulation.cpp src/reproduce/options.cpp
    src/reproduce/generator.cpp src/reproduce/step_control.cpp src/reproduce/reproduction.cpp
    src/evaluate/metrics.cpp
    src/evaluate/similarity.cpp src/evaluate/convergence_check.cpp src/evaluate/fidelity.cpp PROPERTIES UNITY_GROUP numerics)
  set_source_files_properties(src/core/parse.cpp src/core/detail/json.cpp src/io/cleanup.cpp
    src/io/demonstrations.cpp src/io/io.cpp src/io/kinesthetic.cpp src/io/lasa_mat.cpp src/io/model_file.cpp
    src/learn/lssvm_file.cpp src/task/task.cpp src/task/collisions.cpp src/task/sensors.cpp src/task/task_data.cpp src/task/experiment.cpp
    src/task/paper_configs.cpp src/task/training.cpp src/task/tune.cpp src/task/view.cpp src/benchmark/lasa.cpp
    src/benchmark/lasa_methods.cpp src/benchmark/lasa_report.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/published.cpp
    PROPERTIES UNITY_GROUP files)
  # One unity file each for the other targets: most of their cost is the instances shared between their
  # files (pybind11's casters, CLI11, KDL/MuJoCo wrappers), compiled once instead of once per batch.
  if(TARGET lspbd_robot)
    set_target_properties(lspbd_robot PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  # No precompiled header for the CLI: its one unity file took as long with one as without (26 s), so the
  # header's own 10 s were lost.
  if(TARGET lspbd_cli)
    set_target_properties(lspbd_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  if(TARGET lspbd_python)
    set_target_properties(lspbd_python PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
endif()

if(LSPBD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
option(LSPBD_BUILD_FUZZ "Build the libFuzzer targets (clang; see the fuzz preset)" OFF)
if(LSPBD_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
option(LSPBD_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
if(LSPBD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LSPBD_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Package: find_package(lspbd) gives lspbd::lspbd.
include(CMakePackageConfigHelpers)
install(TARGETS lspbd EXPORT lspbdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The arm layer (robot/, sim/) is not part of the installed package yet (docs/arm.md).
install(DIRECTORY include/lspbd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN robot EXCLUDE PATTERN sim EXCLUDE)
install(EXPORT lspbdTargets NAMESPACE lspbd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspbd)
configure_package_config_file(cmake/lspbdConfig.cmake.in ${PROJECT_BINARY_DIR}/lspbdConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspbd)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/lspbdConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/lspbdConfig.cmake ${PROJECT_BINARY_DIR}/lspbdConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lspbd)
