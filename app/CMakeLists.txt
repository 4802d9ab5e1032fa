# The `agedem` command (build/agedem): the only code that prints to the terminal, returns exit
# codes or calls gnuplot. The libraries return values and throw.
add_executable(agedem ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(agedem PRIVATE agedem_scene CLI11::CLI11 agedem_warnings)
set_target_properties(agedem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
