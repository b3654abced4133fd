lsp_add_test(test_ttpi SOURCES test_ttpi.cpp test_policy_evaluation.cpp test_skill_training.cpp LIBS lsp_ttpi)
lsp_add_test(test_values SOURCES test_values.cpp ${PROJECT_SOURCE_DIR}/trainer/bench/lattice_dp.cpp LIBS lsp_ttpi)

lsp_add_test(test_lsp_train SOURCES test_lsp_train.cpp LIBS lsp_ttpi)
target_compile_definitions(test_lsp_train PRIVATE LSP_TRAIN_BINARY="$<TARGET_FILE:lsp-train>" LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
add_dependencies(test_lsp_train lsp-train)

if(TARGET lsp_rl)
  lsp_add_test(test_rl SOURCES test_rl.cpp LIBS lsp_rl)
endif()

# The report writers and `lsp-bench skills` end to end.
lsp_add_test(test_bench SOURCES test_bench.cpp LIBS lsp_report)
target_compile_definitions(test_bench PRIVATE LSP_BENCH_BINARY="$<TARGET_FILE:lsp-bench>")
add_dependencies(test_bench lsp-bench)

# The resumable batch runner: a batch killed with SIGKILL continues where it stopped.
lsp_add_test(test_batch SOURCES test_batch.cpp LIBS lsp_batch lsp_report)
target_compile_definitions(test_batch PRIVATE LSP_BENCH_BINARY="$<TARGET_FILE:lsp-bench>")
add_dependencies(test_batch lsp-bench)
