# Catch2 v2 tests, one executable per source folder, mirroring the source tree.
add_library(lsp_catch_main OBJECT catch_main.cpp)
target_link_libraries(lsp_catch_main PUBLIC Catch2::Catch2 spdlog::spdlog)

# lsp_add_test(NAME SOURCES... LIBS libs...) — one ctest entry per executable.
function(lsp_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:lsp_catch_main>)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE Catch2::Catch2 spdlog::spdlog ${T_LIBS})
  add_test(NAME ${name} COMMAND ${name} --order rand --rng-seed 12345)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2")
endfunction()

foreach(dir base domain tt store skills policy sim trainer planner daemon)
  add_subdirectory(${dir})
endforeach()
