# The skill MDPs (push, pivot, pull, pick, place) behind one small interface, the frame maps, and the
# registry of skill records (what each skill means to the trainer, the planner and verification).
add_library(lsp_skills skill.cpp parameters.cpp push.cpp pivot.cpp velocity_skill.cpp frames.cpp registry.cpp records.cpp)
target_include_directories(lsp_skills PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_skills PUBLIC lsp_base lsp_tt nlohmann_json::nlohmann_json spdlog::spdlog)
