# The `agedem` command (build/agedem) and agedem_app, its subcommands (one per file in src/,
# plus gnuplot in Plot.cpp): the only code that prints to the terminal, returns exit codes or
# calls gnuplot. The libraries return values and throw; app/ formats and maps exceptions to
# exit codes (0 ok, 1 run failed, 2 bad input).
file(GLOB AGEDEM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(agedem_app ${AGEDEM_APP_SOURCES})
target_include_directories(agedem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(agedem_app PUBLIC agedem_scene agedem_surface
  PRIVATE nlohmann_json::nlohmann_json agedem_warnings)
if(MPI_CXX_FOUND)
  target_link_libraries(agedem_app PRIVATE MPI::MPI_CXX)
  # The C API only (no deprecated C++ bindings).
  target_compile_definitions(agedem_app PRIVATE AGEDEM_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()

add_executable(agedem ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(agedem PRIVATE agedem_app CLI11::CLI11 agedem_warnings)
set_target_properties(agedem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
