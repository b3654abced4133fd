lsp_add_test(test_policy SOURCES test_tt_policy.cpp test_rollout.cpp LIBS lsp_policy)
