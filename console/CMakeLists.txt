# What the page draws, as JSON (console/cell_views.h): the console serves it, the run's report
# (app/) carries it in its page. A library of its own, on the modules below the cell job, so that
# both can use it without the report depending on the console.
add_library(cellplan_cell_views STATIC src/cell_views.cpp)
target_include_directories(cellplan_cell_views PUBLIC include)
target_link_libraries(cellplan_cell_views PUBLIC cellplan::execution cellplan::planning cellplan::perception cellplan::geometry
  nlohmann_json::nlohmann_json PRIVATE cellplan_warnings)

# The operator console (`cellplan ui`): the HTTP server on cpp-httplib, and the page.
add_library(cellplan_console STATIC
  src/cell_session.cpp
  src/console.cpp
  src/dataset_folder.cpp
  src/http_server.cpp
  src/operator_seat.cpp
)
add_library(cellplan::console ALIAS cellplan_console)
target_include_directories(cellplan_console PUBLIC include PRIVATE src)
target_link_libraries(cellplan_console PUBLIC cellplan::geometry
  PRIVATE cellplan::cell cellplan_cell_views cellplan::execution cellplan::planning cellplan::perception PkgConfig::HTTPLIB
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
  # The run's report page: the same view and timeline, one classic script that report.html
  # carries inline (app/src/report.cpp reads it from web/ beside the cellplan program).
  add_custom_command(
    OUTPUT ${CONSOLE_WEB_OUT}/report.js
    COMMAND ${ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/web/src/report.js --bundle --minify --format=iife --target=es2020
            --log-level=warning --outfile=${CONSOLE_WEB_OUT}/report.js
    DEPENDS ${CONSOLE_WEB_SOURCES} web/package-lock.json
    COMMENT "Bundling the report's page"
    VERBATIM)
  add_custom_target(console_web ALL DEPENDS ${CONSOLE_WEB_OUT}/app.js ${CONSOLE_WEB_OUT}/report.js)
  add_dependencies(cellplan console_web)  # its ui serves the page, its run's report carries report.js
else()
  message(WARNING "The console's page is not built: its npm packages are missing (scripts/setup.sh installs them)")
endif()
