# Layers, bottom to top; each folder's header says what it is for.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(synth)
add_subdirectory(matching)
add_subdirectory(pose)
add_subdirectory(eval)
add_subdirectory(pipeline)
add_subdirectory(cli)
