# agedem_scene: the scene library: TOML scene specs and their validation, the builder that
# turns a spec into a Simulation, and the runners that run it and write its outputs.
file(GLOB AGEDEM_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agedem_scene ${AGEDEM_SCENE_SOURCES})
target_include_directories(agedem_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_scene PUBLIC agedem_engine agedem_corrosion agedem_surface
  PRIVATE tomlplusplus::tomlplusplus NLopt::nlopt nlohmann_json::nlohmann_json spdlog::spdlog agedem_warnings)
target_compile_definitions(agedem_scene PRIVATE AGEDEM_VERSION="${PROJECT_VERSION}")
