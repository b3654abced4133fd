# The skill MDPs (push, pivot, pull, pick, place) behind one small interface, and the frame maps.
add_library(lsp_skills skill.cpp parameters.cpp push.cpp pivot.cpp velocity_skill.cpp frames.cpp)
target_include_directories(lsp_skills PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_skills PUBLIC lsp_tt nlohmann_json::nlohmann_json spdlog::spdlog)
