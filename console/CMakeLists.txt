# The operator console (`cellplan ui`): the HTTP server on cpp-httplib, and the page.
add_library(cellplan_console STATIC
  src/cell_session.cpp
  src/cell_views.cpp
  src/console.cpp
  src/dataset_folder.cpp
  src/http_server.cpp
  src/operator_seat.cpp
)
add_library(cellplan::console ALIAS cellplan_console)
target_include_directories(cellplan_console PUBLIC include PRIVATE src)
target_link_libraries(cellplan_console PUBLIC cellplan::geometry
  PRIVATE cellplan::cell cellplan::execution cellplan::planning cellplan::perception PkgConfig::HTTPLIB
          nlohmann_json::nlohmann_json Threads::Threads cellplan_warnings)

# The page: three.js and our code bundled by esbuild (both from npm, installed by
# scripts/setup.sh) into web/ beside the cellplan program, so the page needs no internet.
set(CONSOLE_WEB_OUT ${CMAKE_BINARY_DIR}/app/web)
set(ESBUILD ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/.bin/esbuild)
file(GLOB CONSOLE_WEB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/src/*.js)
if(EXISTS ${ESBUILD})
  add_custom_command(
    OUTPUT ${CONSOLE_WEB_OUT}/app.js ${CONSOLE_WEB_OUT}/index.html ${CONSOLE_WEB_OUT}/style.css
    COMMAND ${ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/web/src/main.js --bundle --minify --format=esm --target=es2020
            --log-level=warning --outfile=${CONSOLE_WEB_OUT}/app.js
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/web/style.css ${CONSOLE_WEB_OUT}/
    DEPENDS ${CONSOLE_WEB_SOURCES} web/index.html web/style.css web/package-lock.json
    COMMENT "Bundling the console's page"
    VERBATIM)
  add_custom_target(console_web ALL DEPENDS ${CONSOLE_WEB_OUT}/app.js)
else()
  message(WARNING "The console's page is not built: its npm packages are missing (scripts/setup.sh installs them)")
endif()
