# agedem_corrosion: stress-corrosion law and the two clocks (stepped PSC, event-driven CVODE).
# Depends on the engine, SUNDIALS (CVODE, serial N_Vector) and Boost.Math (header-only: the
# quadrature of the analytic oracles, Oracles.cpp).
find_package(Boost 1.74 REQUIRED)
file(GLOB AGEDEM_CORROSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agedem_corrosion ${AGEDEM_CORROSION_SOURCES})
target_include_directories(agedem_corrosion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_corrosion PUBLIC agedem_engine
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial Boost::headers agedem_warnings)
