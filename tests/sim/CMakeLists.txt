# MuJoCo world tests: the generated scene, pushing against the analytic pusher-slider model, grasping.
if(TARGET lsp_sim)
  lsp_add_test(test_sim SOURCES test_world.cpp LIBS lsp_sim)
endif()
