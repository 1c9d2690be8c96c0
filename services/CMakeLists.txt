# One directory per pipeline stage (lib/: the algorithm, no DDS; src/: the thin process), and tools/.
add_subdirectory(ingest)
add_subdirectory(sync)
add_subdirectory(detect)
add_subdirectory(cluster)
add_subdirectory(track)
add_subdirectory(tools)
