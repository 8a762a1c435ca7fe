# The `lspbd` Python package: the compiled module `_lspbd` beside the pure-Python files, laid out in
# <build>/python/lspbd so that PYTHONPATH=<build>/python works without installing.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(lspbd_python MODULE
  module.cpp demonstrations.cpp lssvm.cpp motion_model.cpp velocity_field.cpp reproduction.cpp geometry.cpp
  task.cpp metrics.cpp experiment.cpp lasa.cpp registry.cpp perception.cpp)
target_link_libraries(lspbd_python PRIVATE lspbd::lspbd)
if(TARGET lspbd::robot)  # the arm's kinematics (lspbd.arm_ik) when the arm layer is built
  target_sources(lspbd_python PRIVATE arm.cpp)
  target_link_libraries(lspbd_python PRIVATE lspbd::robot)
  target_compile_definitions(lspbd_python PRIVATE LSPBD_PYTHON_ARM=1)
endif()
target_compile_options(lspbd_python PRIVATE ${LSPBD_ARCH_FLAGS} -Wno-restrict)
set(LSPBD_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/lspbd)
set_target_properties(lspbd_python PROPERTIES OUTPUT_NAME _lspbd LIBRARY_OUTPUT_DIRECTORY ${LSPBD_PYTHON_DIR})
set(copied)
foreach(f __init__.py __main__.py plot.py sklearn.py _friendly.py _cli.py _lspbd.pyi py.typed)
  add_custom_command(OUTPUT ${LSPBD_PYTHON_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/python/lspbd/${f} ${LSPBD_PYTHON_DIR}/${f}
    DEPENDS ${PROJECT_SOURCE_DIR}/python/lspbd/${f})
  list(APPEND copied ${LSPBD_PYTHON_DIR}/${f})
endforeach()
add_custom_target(lspbd_python_files ALL DEPENDS ${copied})
if(LSPBD_PYTHON_INSTALL_DIR)
  install(TARGETS lspbd_python LIBRARY DESTINATION ${LSPBD_PYTHON_INSTALL_DIR}/lspbd)
  install(FILES ${PROJECT_SOURCE_DIR}/python/lspbd/__init__.py ${PROJECT_SOURCE_DIR}/python/lspbd/__main__.py
                ${PROJECT_SOURCE_DIR}/python/lspbd/plot.py ${PROJECT_SOURCE_DIR}/python/lspbd/sklearn.py
                ${PROJECT_SOURCE_DIR}/python/lspbd/_friendly.py ${PROJECT_SOURCE_DIR}/python/lspbd/_cli.py ${PROJECT_SOURCE_DIR}/python/lspbd/_lspbd.pyi
                ${PROJECT_SOURCE_DIR}/python/lspbd/py.typed DESTINATION ${LSPBD_PYTHON_INSTALL_DIR}/lspbd)
endif()
