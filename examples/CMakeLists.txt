# examples/: small programs a new user copies.
# embed: create a world, strike a particle, step, read speeds, checkpoint
# (the program docs/api.md walks through). tests/ runs it.
add_executable(embed embed.cpp)
target_link_libraries(embed PRIVATE rubble_engine rubble_options)
