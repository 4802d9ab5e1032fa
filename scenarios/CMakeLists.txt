# agedem_scenario: TOML scene specs, validation, builders, runners; and the `agedem` CLI.
file(GLOB AGEDEM_SCENARIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
agedem_nonempty_sources(AGEDEM_SCENARIO_SOURCES)
add_library(agedem_scenario ${AGEDEM_SCENARIO_SOURCES})
target_include_directories(agedem_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_scenario PUBLIC agedem_engine agedem_corrosion agedem_surface
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json agedem_warnings)

add_executable(agedem app/main.cpp)
target_link_libraries(agedem PRIVATE agedem_scenario CLI11::CLI11 agedem_warnings)
set_target_properties(agedem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
