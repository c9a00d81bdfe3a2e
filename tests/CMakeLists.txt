# Whole-pipeline tests through the real COLMAP binary (unit tests sit beside the code they test).
add_subdirectory(e2e)
