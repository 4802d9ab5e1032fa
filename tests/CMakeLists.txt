# One GoogleTest executable per module (label `unit`, the default suite), plus an opt-in
# validation executable per module for long physics runs (label `validation`):
#   ctest -L unit          # what CI and the README run
#   ctest -L validation    # long runs, opt-in
include(GoogleTest)
function(agedem_gtest_exe exe label dir)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${exe} ${sources})
  target_link_libraries(${exe} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main agedem_warnings)
  # tests/support: shared fixtures (#include <agedem/test/...>).
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_compile_definitions(${exe} PRIVATE AGEDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${exe} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

function(agedem_module_tests name)
  agedem_gtest_exe(agedem_${name}_tests unit ${CMAKE_CURRENT_SOURCE_DIR}/${name} ${ARGN})
  agedem_gtest_exe(agedem_${name}_validation validation
    ${CMAKE_CURRENT_SOURCE_DIR}/${name}/validation ${ARGN})
endfunction()

agedem_module_tests(engine agedem_engine)
agedem_module_tests(surface agedem_surface)
agedem_module_tests(corrosion agedem_corrosion)
agedem_module_tests(scene agedem_scene nlohmann_json::nlohmann_json)
# ShippedScenesTest parses every scenarios/**/*.toml.
target_compile_definitions(agedem_scene_tests PRIVATE
  AGEDEM_SHIPPED_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# tests/data: scenes, sweeps and calibrations shared by the scene and app tests.
foreach(t agedem_scene_tests agedem_scene_validation)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE
      AGEDEM_SHARED_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  endif()
endforeach()
agedem_module_tests(app agedem_app nlohmann_json::nlohmann_json)
target_compile_definitions(agedem_app_tests PRIVATE
  AGEDEM_SHARED_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# ResumeTest runs the agedem command on tests/app/data scenes as a subprocess.
add_dependencies(agedem_app_tests agedem)
target_compile_definitions(agedem_app_tests PRIVATE
  AGEDEM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/app/data"
  AGEDEM_SHIPPED_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# SweepCommandTest runs `mpirun -n 2 agedem sweep` when the build has MPI.
if(MPI_CXX_FOUND)
  target_compile_definitions(agedem_app_tests PRIVATE AGEDEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
