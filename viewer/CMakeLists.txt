# The browser viewer's script (three.js + urdf-loader + src/), bundled by esbuild into one file that
# `lspbd view` inlines into its pages. node_modules comes from the committed lockfile (npm ci).
option(LSPBD_BUILD_VIEWER "Build the browser viewer's script with npm (npm ci needs the registry once)" ON)
if(LSPBD_BUILD_VIEWER)
  find_program(LSPBD_NPM npm)
  find_program(LSPBD_NODE node)
endif()
set(LSPBD_VIEWER_BUNDLE ${PROJECT_BINARY_DIR}/viewer/lspbd-viewer.js PARENT_SCOPE)
set(bundle ${PROJECT_BINARY_DIR}/viewer/lspbd-viewer.js)
if(LSPBD_NPM AND LSPBD_NODE)
  set(here ${CMAKE_CURRENT_SOURCE_DIR})
  add_custom_command(OUTPUT ${here}/node_modules/.package-lock.json
    COMMAND ${LSPBD_NPM} ci --no-audit --no-fund --ignore-scripts --loglevel=error
    DEPENDS ${here}/package.json ${here}/package-lock.json
    WORKING_DIRECTORY ${here}
    COMMENT "viewer: npm ci (three, urdf-loader, esbuild, puppeteer-core from the lockfile)")
  add_custom_command(OUTPUT ${bundle}
    COMMAND ${here}/node_modules/.bin/esbuild src/main.js --bundle --minify --format=iife --target=es2020
            --log-level=warning --outfile=${bundle}
    DEPENDS ${here}/node_modules/.package-lock.json ${here}/src/main.js ${here}/src/series.js
            ${here}/src/geom.js ${here}/src/perception.js
    WORKING_DIRECTORY ${here}
    COMMENT "viewer: esbuild -> lspbd-viewer.js")
  add_custom_target(lspbd_viewer ALL DEPENDS ${bundle})
  install(FILES ${bundle} DESTINATION ${CMAKE_INSTALL_DATADIR}/lspbd)
  set(LSPBD_HAVE_VIEWER ON PARENT_SCOPE)
else()
  message(STATUS "viewer: off or npm/node not found; lspbd view will say how to build its script")
  set(LSPBD_HAVE_VIEWER OFF PARENT_SCOPE)
endif()
