# MuJoCo world tests: the generated scene, pushing against the analytic pusher-slider model, grasping.
lsp_add_test(test_sim SOURCES test_world.cpp test_physics.cpp LIBS lsp_sim)
