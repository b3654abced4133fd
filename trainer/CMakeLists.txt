# trainer/: TTPI, evaluation metrics, RL baselines, and the lsp-train / lsp-bench programs.
foreach(dir ttpi rl lsp_train bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
