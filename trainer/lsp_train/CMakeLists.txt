# lsp-train: trains the skill library with TTPI into the model store, evaluates and inspects it.
add_executable(lsp-train main.cpp physics_eval.cpp)
target_link_libraries(lsp-train PRIVATE lsp_ttpi lsp_policy lsp_store lsp_sim CLI11::CLI11 spdlog::spdlog OpenMP::OpenMP_CXX)
