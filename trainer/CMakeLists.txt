# trainer/: TTPI, evaluation metrics, RL baselines, and the lsp-train / lsp-bench programs.
add_subdirectory(ttpi)
add_subdirectory(rl)
add_subdirectory(lsp_train)
add_subdirectory(bench)
