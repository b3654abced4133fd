# One executable per engine part; each is added once its source exists.
foreach(part grid tensor_train cross optimize)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${part}.cpp)
    lsp_add_test(test_tt_${part} SOURCES test_${part}.cpp LIBS lsp_tt)
  endif()
endforeach()
