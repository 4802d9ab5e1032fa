# agedem_corrosion: stress-corrosion law and the two clocks (stepped PSC, event-driven CVODE).
# Depends on the engine and SUNDIALS (CVODE, serial N_Vector).
file(GLOB AGEDEM_CORROSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
agedem_nonempty_sources(AGEDEM_CORROSION_SOURCES)
add_library(agedem_corrosion ${AGEDEM_CORROSION_SOURCES})
target_include_directories(agedem_corrosion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_corrosion PUBLIC agedem_engine
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial agedem_warnings)
