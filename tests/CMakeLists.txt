# Whole-pipeline tests through the real COLMAP binary (unit tests sit beside the code they test).
add_subdirectory(e2e)
add_subdirectory(fuzz)    # libFuzzer targets of the binary readers (clang, build/fuzz), label "fuzz"
add_subdirectory(slurm)   # sharded stereo on a real one-node Slurm cluster on localhost (scripts/slurm/), label "slurm"
add_subdirectory(install) # cmake --install into a temporary prefix, the demo from there, cpack -G DEB
