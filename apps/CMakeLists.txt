find_package(CLI11 2.1 REQUIRED)
add_executable(lspbd_cli
  main.cpp
  cmd_experiment.cpp
  cmd_generate_demos.cpp
  cmd_lssvm.cpp
  cmd_tune.cpp
  cmd_predict.cpp
  cmd_reproduce.cpp
  cmd_train.cpp
)
set_target_properties(lspbd_cli PROPERTIES OUTPUT_NAME lspbd)
target_link_libraries(lspbd_cli PRIVATE lspbd::lspbd CLI11::CLI11)
target_compile_options(lspbd_cli PRIVATE ${LSPBD_ARCH_FLAGS} -Wall -Wextra -Wno-restrict)
install(TARGETS lspbd_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
