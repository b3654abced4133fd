# lsp_domain: the parts of a domain's files that the planner, execution and the client all read (the
# scene of geometry.json), parsed once. Header-only Eigen; no HDF5, OpenMP or MuJoCo.
add_library(lsp_domain scene.cpp)
target_include_directories(lsp_domain PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_domain PUBLIC lsp_base nlohmann_json::nlohmann_json Eigen3::Eigen)
