# MuJoCo world tests: the generated scene, pushing against the analytic pusher-slider model, grasping.
lsp_add_test(test_sim SOURCES test_world.cpp test_physics.cpp test_trial.cpp LIBS lsp_sim)
target_compile_definitions(test_sim PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
