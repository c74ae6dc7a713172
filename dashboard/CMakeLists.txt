add_subdirectory(gateway)

# The browser app (dashboard/web): installed from its lockfile (npm ci, into dashboard/web/
# node_modules, which git ignores) and bundled by Vite into the build tree, where the gateway
# serves it from (--web-root build/dashboard/web). Nothing is fetched when the app runs.
option(MAGLEV_BUILD_WEB "build the dashboard's browser app (needs node and npm)" ON)
if(MAGLEV_BUILD_WEB)
  find_program(MAGLEV_NPM npm)
  if(NOT MAGLEV_NPM)
    message(FATAL_ERROR "npm is needed to build the dashboard's browser app: run "
                        "deploy/install-deps.sh, or configure with -DMAGLEV_BUILD_WEB=OFF")
  endif()
  set(web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
  set(MAGLEV_WEB_ROOT ${CMAKE_BINARY_DIR}/dashboard/web CACHE INTERNAL "the built browser app")
  file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${web_src}/src/* ${web_src}/index.html)
  add_custom_command(
    OUTPUT ${web_src}/node_modules/.package-lock.json
    COMMAND ${MAGLEV_NPM} ci --no-audit --no-fund --loglevel=error
    DEPENDS ${web_src}/package.json ${web_src}/package-lock.json
    WORKING_DIRECTORY ${web_src}
    COMMENT "dashboard/web: npm ci (from package-lock.json)")
  add_custom_command(
    OUTPUT ${MAGLEV_WEB_ROOT}/index.html
    COMMAND ${CMAKE_COMMAND} -E env MAGLEV_WEB_OUT=${MAGLEV_WEB_ROOT} ${MAGLEV_NPM} run --silent build
    DEPENDS ${web_src}/node_modules/.package-lock.json ${web_sources} ${web_src}/vite.config.ts
            ${web_src}/tsconfig.json
    WORKING_DIRECTORY ${web_src}
    COMMENT "dashboard/web: type-check and bundle (Vite)")
  add_custom_target(dashboard_web ALL DEPENDS ${MAGLEV_WEB_ROOT}/index.html)
endif()
