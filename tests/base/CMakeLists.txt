lsp_add_test(test_base SOURCES test_base.cpp LIBS lsp_base)
