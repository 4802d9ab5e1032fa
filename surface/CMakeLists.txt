# agedem_surface: self-affine rough surfaces (PSD synthesis, analysis, carving masks).
# FFTW is used here and nowhere else (PRIVATE link: no FFTW type leaks through the headers).
file(GLOB AGEDEM_SURFACE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
agedem_nonempty_sources(AGEDEM_SURFACE_SOURCES)
add_library(agedem_surface ${AGEDEM_SURFACE_SOURCES})
target_include_directories(agedem_surface PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_surface PRIVATE PkgConfig::FFTW3 agedem_warnings)
