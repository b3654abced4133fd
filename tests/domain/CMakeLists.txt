# geometry.json's scene, parsed once for the planner, execution and the client.
lsp_add_test(test_domain SOURCES test_scene.cpp LIBS lsp_domain)
target_compile_definitions(test_domain PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
