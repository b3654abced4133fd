# TTPI: the trainer of the skill library (value and advantage by TT-cross), training profiles,
# evaluation metrics (success rate, value prediction) and training into the model store.
add_library(lsp_ttpi ttpi.cpp policy_evaluation.cpp metrics.cpp profiles.cpp skill_store.cpp)
target_include_directories(lsp_ttpi PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(lsp_ttpi PRIVATE LSP_VERSION="${PROJECT_VERSION}")
target_link_libraries(lsp_ttpi PUBLIC lsp_policy lsp_skills lsp_store lsp_tt nlohmann_json::nlohmann_json PRIVATE spdlog::spdlog)
