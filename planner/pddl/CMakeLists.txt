# lsp_pddl: PDDL parser (:strips :typing :negative-preconditions :equality) and STRIPS grounding.
add_library(lsp_pddl
  parse_error.cpp
  sexpr.cpp
  domain.cpp
  atom_set.cpp
  task.cpp)
target_include_directories(lsp_pddl PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(lsp_pddl PUBLIC cxx_std_17)
