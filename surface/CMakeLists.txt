# agedem_surface: self-affine rough surfaces (PSD synthesis, analysis, carving masks).
# FFTW is used here and nowhere else (PRIVATE link: no FFTW type leaks through the headers).
# Logs through its own spdlog logger, "surface".
file(GLOB AGEDEM_SURFACE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agedem_surface ${AGEDEM_SURFACE_SOURCES})
target_include_directories(agedem_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_surface PRIVATE PkgConfig::FFTW3 nlohmann_json::nlohmann_json
  spdlog::spdlog agedem_warnings)

# Timing of generation + analysis at 512^2, 2048^2, 4096^2 (not a test; run by hand).
add_executable(agedem_surface_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench/surface_bench.cpp)
target_link_libraries(agedem_surface_bench PRIVATE agedem_surface agedem_warnings)
