# One executable per engine part.
foreach(part grid tensor_train cross optimize)
  lsp_add_test(test_tt_${part} SOURCES test_${part}.cpp LIBS lsp_tt)
endforeach()
