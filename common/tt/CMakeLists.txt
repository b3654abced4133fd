# The tensor-train engine: grids, the TT value type, TT-cross, TT optimisation.
add_library(lsp_tt grid.cpp tensor_train.cpp cross.cpp optimize.cpp)
target_include_directories(lsp_tt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lsp_tt PUBLIC lsp_base Eigen3::Eigen OpenMP::OpenMP_CXX)
