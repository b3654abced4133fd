# common/: the floor both the trainer and the planner stand on. Never depends on them.
# Order matters: a library is added after the ones it links to.
add_subdirectory(base)
add_subdirectory(domain)
add_subdirectory(tt)
add_subdirectory(store)
add_subdirectory(skills)
add_subdirectory(policy)
add_subdirectory(sim)
add_subdirectory(report)
