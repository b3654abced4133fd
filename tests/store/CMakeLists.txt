# The model store tests also write corrupt files with HDF5 directly.
if(TARGET HDF5::HDF5)
  lsp_add_test(test_store SOURCES test_model_store.cpp LIBS lsp_store HDF5::HDF5)
else()
  lsp_add_test(test_store SOURCES test_model_store.cpp LIBS lsp_store ${HDF5_LIBRARIES})
  target_include_directories(test_store SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(test_store PRIVATE ${HDF5_DEFINITIONS})
endif()
