# Planner tests, one executable per part. To add a part: append it to the list.
lsp_add_test(test_planner_pddl SOURCES test_pddl.cpp LIBS lsp_pddl)
target_compile_definitions(test_planner_pddl PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
foreach(part geometry optimizer mcts lsp request verification service bench folded symbolic_start value_rounding)
  lsp_add_test(test_planner_${part} SOURCES test_${part}.cpp LIBS lsp_planner lsp_bench_data)
  target_compile_definitions(test_planner_${part} PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
endforeach()

# lsp-plan-bench end to end (trains a tiny store with lsp-train).
lsp_add_test(test_plan_bench SOURCES test_plan_bench.cpp LIBS lsp_report)
target_compile_definitions(test_plan_bench PRIVATE LSP_PLAN_BENCH_BINARY="$<TARGET_FILE:lsp-plan-bench>")
add_dependencies(test_plan_bench lsp-plan-bench)

# A skill that only the test knows, trained (tiny), stored, loaded, planned with and executed in
# MuJoCo: the skill seams.
lsp_add_test(test_planner_new_skill SOURCES test_new_skill.cpp LIBS lsp_planner lsp_execution lsp_ttpi)

# The planner's value term against the discounted reward of rolling a trained tiny model's policy out.
lsp_add_test(test_planner_plan_values SOURCES test_plan_values.cpp LIBS lsp_planner lsp_ttpi)
target_compile_definitions(test_planner_plan_values PRIVATE LSP_DOMAINS_DIR="${PROJECT_SOURCE_DIR}/models/domains")
