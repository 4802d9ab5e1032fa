# agedem_engine: particles, bonds, contacts, walls, integrator, relaxation, servo, packing.
# Depends on Eigen, spdlog, CHOLMOD and (optionally) OpenMP. Nothing here knows about corrosion or FFTW.
file(GLOB_RECURSE AGEDEM_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agedem_engine ${AGEDEM_ENGINE_SOURCES})
target_include_directories(agedem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_engine PUBLIC Eigen3::Eigen spdlog::spdlog PRIVATE agedem_warnings)
if(AGEDEM_OPENMP)
  target_link_libraries(agedem_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
# Implicit equilibrium: CHOLMOD (SuiteSparse) LDL' with rank-k updates and downdates.
find_path(CHOLMOD_INCLUDE_DIR suitesparse/cholmod.h REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(agedem_engine PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(agedem_engine PRIVATE ${CHOLMOD_LIBRARY} ${CMAKE_DL_LIBS})
