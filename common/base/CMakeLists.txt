# lsp_base: π, the number grammar of domain files and flags, and the wording of lists and limits.
add_library(lsp_base numbers.cpp text.cpp)
target_include_directories(lsp_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_base PUBLIC nlohmann_json::nlohmann_json)
