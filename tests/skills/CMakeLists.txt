# Skill MDP tests: pusher-slider mechanics, frame maps, and the interface over all five skills.
lsp_add_test(test_skills SOURCES test_push.cpp test_frames.cpp test_skills.cpp LIBS lsp_skills)
