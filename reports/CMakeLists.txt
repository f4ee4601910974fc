# Comparison reports: HTML with Vega-Lite plots, Markdown, CSV. Reads the results database only.
file(GLOB_RECURSE reports_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(beamride_reports STATIC ${reports_sources})
target_include_directories(beamride_reports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(beamride_reports PUBLIC beamride_db nlohmann_json::nlohmann_json fmt::fmt)
# The JavaScript for the plots comes from npm (package-lock.json at the top of the tree) and is
# inlined into each report; its location is baked in, BEAMRIDE_JS_DIR overrides it at run time.
target_compile_definitions(beamride_reports PRIVATE BEAMRIDE_JS_DIR="${PROJECT_SOURCE_DIR}/node_modules")
